#include "infer/veto_model.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "classical/hole_fill.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/parallel.h"
#include "core/threads.h"
#include "infer/bundled_data.h"
#include "infer/json_matrix.h"

namespace tristereo {

namespace {

constexpr int kMaxLayers = 16;

// The k x k mean, borders replicated (train_veto.py's box).
cv::Mat box(const cv::Mat& a, int k) {
  cv::Mat out;
  cv::blur(a, out, cv::Size(k, k), cv::Point(-1, -1), cv::BORDER_REPLICATE);
  return out;
}

// The value each pixel would take as a hole: the background of its nearest kept neighbours
// along the row, itself left out (the smaller of both, else the one; 0: none).
cv::Mat dropped_values(const cv::Mat& matcher) {
  cv::Mat out(matcher.size(), CV_32FC1);
  std::vector<float> right(static_cast<size_t>(matcher.cols));
  for (int y = 0; y < matcher.rows; ++y) {
    const float* m = matcher.ptr<float>(y);
    float next = 0;
    for (int x = matcher.cols - 1; x >= 0; --x) {
      right[static_cast<size_t>(x)] = next;
      if (m[x] > 0) next = m[x];
    }
    float last = 0;
    float* o = out.ptr<float>(y);
    for (int x = 0; x < matcher.cols; ++x) {
      const float r = right[static_cast<size_t>(x)];
      o[x] = background_between(last, r);
      if (m[x] > 0) last = m[x];
    }
  }
  return out;
}

// |forward difference| along x (dx) or y, 0 at the last column or row.
cv::Mat forward_difference(const cv::Mat& grey, bool dx) {
  cv::Mat out = cv::Mat::zeros(grey.size(), CV_32FC1);
  const cv::Rect from =
      dx ? cv::Rect(1, 0, grey.cols - 1, grey.rows) : cv::Rect(0, 1, grey.cols, grey.rows - 1);
  const cv::Rect to =
      dx ? cv::Rect(0, 0, grey.cols - 1, grey.rows) : cv::Rect(0, 0, grey.cols, grey.rows - 1);
  if (from.area() > 0) cv::absdiff(grey(from), grey(to), out(to));
  return out;
}

float clip(float v, float bound) { return std::clamp(v, -bound, bound); }

// A model file's 'features': names of kVetoFeatures in its order, all of them (empty indices) or
// some; Error naming `path` and the tool's list otherwise.
std::vector<int> parse_features(const nlohmann::json& features, const std::string& path) {
  std::vector<int> indices;
  bool ok = features.is_array() && !features.empty();
  for (size_t i = 0; ok && i < features.size(); ++i) {
    const auto* begin = std::begin(kVetoFeatures);
    const auto* at = std::find_if(begin, std::end(kVetoFeatures), [&](const char* name) {
      return features[i].is_string() && features[i] == name;
    });
    const int index = static_cast<int>(at - begin);
    ok = index < kVetoFeatureCount && (indices.empty() || index > indices.back());
    indices.push_back(index);
  }
  if (!ok) {
    std::string names;
    for (const char* f : kVetoFeatures) names += (names.empty() ? "" : ", ") + std::string(f);
    throw Error(path + ": 'features' must list this tool's, or some of them, in order: " + names);
  }
  if (static_cast<int>(indices.size()) == kVetoFeatureCount) indices.clear();
  return indices;
}

// The columns of `features` the model reads (all: `features` itself).
cv::Mat model_inputs(const VetoModel& model, const cv::Mat& features) {
  if (model.inputs.empty()) return features;
  cv::Mat out(features.rows, model.input_count(), CV_32FC1);
  for (int c = 0; c < out.cols; ++c) features.col(model.inputs[size_t(c)]).copyTo(out.col(c));
  return out;
}

}  // namespace

VetoModel parse_veto_model(const std::string& text, const std::string& path) {
  const nlohmann::json j = parse_json_object(text, path, "a veto model");
  for (const auto& [key, value] : j.items()) {
    if (key != "format" && key != "version" && key != "features" && key != "threshold" &&
        key != "layers") {
      throw Error(path + ": unknown veto model field '" + key +
                  "' (known: format, version, features, threshold, layers)");
    }
  }
  // Compared as JSON values: a format that is not a string is not ours either (value() threw).
  if (!j.contains("format") || j["format"] != "tristereo-veto-mlp" || !j.contains("version") ||
      j["version"] != 1) {
    throw Error(path + ": not a veto model (expected format \"tristereo-veto-mlp\", version 1)");
  }
  VetoModel model;
  model.inputs = parse_features(j.contains("features") ? j["features"] : nlohmann::json(), path);
  if (!j.contains("threshold") || !j["threshold"].is_number() ||
      !(j["threshold"].get<double>() > 0 && j["threshold"].get<double>() < 1)) {
    throw Error(path + ": 'threshold' must be a number in (0, 1)");
  }
  model.threshold = j["threshold"].get<double>();
  const auto& layers = j.contains("layers") ? j["layers"] : nlohmann::json();
  if (!layers.is_array() || layers.empty() || layers.size() > kMaxLayers) {
    throw Error(path + ": 'layers' must be an array of 1 to " + std::to_string(kMaxLayers) +
                " layers");
  }
  int inputs = model.input_count();
  for (size_t i = 0; i < layers.size(); ++i) {
    const std::string what = path + ": layer " + std::to_string(i);
    const auto& l = layers[i];
    if (!l.is_object() || !l.contains("weight") || !l.contains("bias") || l.size() != 2) {
      throw Error(what + ": expected an object of 'weight' and 'bias'");
    }
    VetoModel::Layer layer{parse_json_matrix(l["weight"], true, what + " weight"),
                           parse_json_matrix(l["bias"], false, what + " bias")};
    if (layer.weight.cols != inputs || layer.bias.cols != layer.weight.rows) {
      throw Error(what + ": expected a weight of " + std::to_string(inputs) +
                  " inputs and a bias of its outputs, got " + std::to_string(layer.weight.rows) +
                  " x " + std::to_string(layer.weight.cols) + " and " +
                  std::to_string(layer.bias.cols));
    }
    inputs = layer.weight.rows;
    model.layers.push_back(layer);
  }
  if (inputs != 1)
    throw Error(path + ": the last layer must give 1 output, got " + std::to_string(inputs));
  return model;
}

std::shared_ptr<const VetoModel> read_veto_model(const std::string& path) {
  const std::vector<uint8_t> bytes = read_file_bytes(path);
  return std::make_shared<const VetoModel>(
      parse_veto_model(std::string(bytes.begin(), bytes.end()), path));
}

namespace {

// none (nullptr), bundled (the file at `bundled`) or a model file.
std::shared_ptr<const VetoModel> named_model(const std::string& name, const std::string& bundled) {
  if (name == "none") return nullptr;
  return read_veto_model(name == "bundled" ? bundled : name);
}

}  // namespace

std::shared_ptr<const VetoModel> named_veto_model(const std::string& name) {
  return named_model(name, bundled_veto_model_path());
}

std::shared_ptr<const VetoModel> named_pair_veto_model(const std::string& name) {
  return named_model(name, bundled_pair_veto_model_path());
}

cv::Mat veto_features(const cv::Mat& left, const cv::Mat& matcher,
                      const cv::Mat& matcher_confidence, const cv::Mat& network,
                      const cv::Mat& network_confidence) {
  CV_Assert(left.type() == CV_32FC3 && matcher.type() == CV_32FC1 &&
            matcher_confidence.type() == CV_32FC1 && network.type() == CV_32FC1 &&
            network_confidence.type() == CV_32FC1);
  CV_Assert(left.size() == matcher.size() && matcher_confidence.size() == matcher.size() &&
            network.size() == matcher.size() && network_confidence.size() == matcher.size());
  cv::Mat grey;
  cv::transform(left, grey, cv::Matx13f(1 / 3.f, 1 / 3.f, 1 / 3.f));
  const cv::Mat texture = box(forward_difference(grey, true) + forward_difference(grey, false), 5);
  cv::Mat kept;
  cv::Mat(matcher > 0).convertTo(kept, CV_32FC1, 1.0 / 255);
  const cv::Mat values = matcher.mul(kept);
  const cv::Mat share = box(kept, 9);
  cv::Mat count = cv::max(box(kept, 5), 1e-3);
  const cv::Mat mean = box(values, 5) / count;
  const cv::Mat square = box(values.mul(values), 5) / count;
  const cv::Mat dropped = dropped_values(matcher);
  cv::Mat f(matcher.rows * matcher.cols, kVetoFeatureCount, CV_32FC1);
  for (int y = 0; y < matcher.rows; ++y) {
    const float *s = matcher.ptr<float>(y), *n = network.ptr<float>(y), *d = dropped.ptr<float>(y),
                *m = mean.ptr<float>(y), *sq = square.ptr<float>(y),
                *sc = matcher_confidence.ptr<float>(y), *nc = network_confidence.ptr<float>(y),
                *t = texture.ptr<float>(y), *k = share.ptr<float>(y);
    for (int x = 0; x < matcher.cols; ++x) {
      const float spread = std::sqrt(std::max(sq[x] - m[x] * m[x], 0.f));
      float* row = f.ptr<float>(y * matcher.cols + x);
      const float v[kVetoFeatureCount] = {sc[x],
                                          s[x] / 128,
                                          clip((d[x] - s[x]) / 16, 4),
                                          10 * t[x],
                                          k[x],
                                          spread / 8,
                                          clip((m[x] - s[x]) / 8, 4),
                                          nc[x],
                                          n[x] / 128,
                                          clip((n[x] - s[x]) / 16, 4),
                                          std::min(std::abs(n[x] - s[x]) / 16, 4.f),
                                          clip((n[x] - d[x]) / 16, 4)};
      std::copy(v, v + kVetoFeatureCount, row);
    }
  }
  return f;
}

cv::Mat veto_probability(const VetoModel& model, const cv::Mat& features) {
  CV_Assert(features.type() == CV_32FC1 && features.cols == kVetoFeatureCount);
  // Blocks of rows, so that each layer's activations stay in the cache, on the tool's threads.
  constexpr int kBlock = 4096;
  cv::Mat out(features.rows, 1, CV_32FC1);
  parallel_for((features.rows + kBlock - 1) / kBlock, tool_threads(), [&](int64_t b) {
    const cv::Range rows(static_cast<int>(b) * kBlock,
                         std::min(features.rows, static_cast<int>(b + 1) * kBlock));
    cv::Mat h = model_inputs(model, features.rowRange(rows));
    for (size_t i = 0; i < model.layers.size(); ++i) {
      const VetoModel::Layer& l = model.layers[i];
      cv::Mat next;
      cv::gemm(h, l.weight, 1, cv::repeat(l.bias, h.rows, 1), 1, next, cv::GEMM_2_T);
      if (i + 1 < model.layers.size()) next = cv::max(next, 0);
      h = next;
    }
    cv::Mat e;
    cv::exp(-h, e);
    cv::Mat(1 / (1 + e)).copyTo(out.rowRange(rows));
  });
  return out;
}

cv::Mat learned_vetoed(const VetoModel& model, const cv::Mat& left, const cv::Mat& matcher,
                       const cv::Mat& matcher_confidence, const cv::Mat& network,
                       const cv::Mat& network_confidence) {
  const cv::Mat p = veto_probability(model, veto_features(left, matcher, matcher_confidence,
                                                          network, network_confidence))
                        .reshape(1, matcher.rows);
  return (matcher > 0) & (p > model.threshold);
}

cv::Mat without_learned_vetoed(const VetoModel& model, const cv::Mat& left, const cv::Mat& matcher,
                               const cv::Mat& matcher_confidence, const cv::Mat& network,
                               const cv::Mat& network_confidence) {
  cv::Mat out = matcher.clone();
  out.setTo(0,
            learned_vetoed(model, left, matcher, matcher_confidence, network, network_confidence));
  return out;
}

}  // namespace tristereo
