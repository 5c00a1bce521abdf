#include "train/train_config.h"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.h"

namespace tristereo {

namespace {

using nlohmann::json;

class Reader {
 public:
  Reader(const json& j, std::string path, const std::string& source)
      : j_(j), path_(std::move(path)), source_(source) {}

  template <typename T>
  T get(const std::string& key, T fallback) const {
    if (!j_.contains(key)) return fallback;
    try {
      return j_.at(key).get<T>();
    } catch (const json::exception&) {
      throw Error(source_ + ": " + where(key) + " has the wrong type (" + j_.at(key).dump() + ")");
    }
  }
  template <typename T>
  T required(const std::string& key) const {
    if (!j_.contains(key)) throw Error(source_ + ": " + where(key) + " is required");
    return get<T>(key, T{});
  }
  Reader child(const std::string& key) const {
    if (!j_.contains(key) || !j_.at(key).is_object()) {
      throw Error(source_ + ": " + where(key) + " must be an object");
    }
    return Reader(j_.at(key), where(key), source_);
  }
  bool has(const std::string& key) const { return j_.contains(key); }
  std::string where(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }
  const json& raw() const { return j_; }
  const std::string& source() const { return source_; }

 private:
  const json& j_;
  std::string path_;
  const std::string& source_;
};

std::string resolve(const std::string& p, const std::string& base) {
  if (p.empty() || std::filesystem::path(p).is_absolute()) return p;
  return (std::filesystem::path(base) / p).lexically_normal().string();
}

DatasetSpec read_dataset(const Reader& r, const std::string& base) {
  DatasetSpec d;
  const std::string kind = r.required<std::string>("kind");
  if (kind == "synthetic") {
    d.synthetic = true;
    d.count = r.required<int64_t>("count");
    if (d.count <= 0) throw Error(r.source() + ": " + r.where("count") + " must be positive");
    d.synth.height = r.get<int>("height", d.synth.height);
    d.synth.width = r.get<int>("width", d.synth.width);
    d.synth.seed = r.get<uint64_t>("seed", d.synth.seed);
    d.synth.ratio = r.get<double>("ratio", d.synth.ratio);
    d.synth.focal = r.get<double>("focal", d.synth.focal);
    d.synth.threads = 1;  // the trainer parallelises the network
    try {
      d.synth.validate();
    } catch (const Error& e) {
      throw Error(r.source() + ": " + r.where("kind") + ": " + e.what());
    }
    return d;
  }
  d.files.kind = kind;
  d.files.root = resolve(r.required<std::string>("root"), base);
  d.files.list = resolve(r.get<std::string>("list", ""), base);
  d.files.middlebury_scale = r.get<double>("middlebury_scale", d.files.middlebury_scale);
  d.files.pattern = r.get<std::string>("pattern", d.files.pattern);
  d.files.view_tokens = r.get<std::vector<std::string>>("views", d.files.view_tokens);
  return d;
}

LossConfig read_loss(const Reader& r, bool supervised, const ModelConfig& model) {
  LossConfig l;
  l.lambda_d = supervised ? 1.0 : 0.0;
  l.lambda_p = supervised ? 0.0 : 1.0;
  l.lambda_s = supervised ? 0.0 : 0.1;
  if (r.has("loss")) {
    const Reader lr = r.child("loss");
    l.lambda_d = lr.get<double>("lambda_d", l.lambda_d);
    l.lambda_p = lr.get<double>("lambda_p", l.lambda_p);
    l.lambda_s = lr.get<double>("lambda_s", l.lambda_s);
    l.huber_delta = lr.get<double>("huber_delta", l.huber_delta);
    l.alpha = lr.get<double>("alpha", l.alpha);
    l.views = parse_photometric_views(lr.get<std::string>("photometric_views", "right"));
    l.output_weights = lr.get<std::vector<double>>("output_weights", l.output_weights);
    if (l.output_weights.size() != 2) {
      throw Error(lr.source() + ": " + lr.where("output_weights") +
                  " must hold two weights (classif0, classif1)");
    }
  }
  if (!supervised && l.lambda_d > 0) {
    throw Error(r.source() + ": " + r.where("loss.lambda_d") +
                " must be 0 in a self-supervised stage (no ground truth)");
  }
  l.maxdisp = static_cast<double>(model.maxdisp);
  l.ratio = model.ratio;
  return l;
}

}  // namespace

std::unique_ptr<Dataset> DatasetSpec::open() const {
  if (synthetic) return make_synthetic_dataset(synth, count);
  return make_dataset(files);
}

TrainConfig parse_train_config(const std::string& text, const std::string& source,
                               const std::string& base) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw Error(source + ": not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object()) throw Error(source + ": the config must be a JSON object");
  TrainConfig c;
  c.source = source;
  const Reader r(j, "", c.source);
  c.output = resolve(r.get<std::string>("output", c.output), base);
  c.model.variant = r.get<std::string>("variant", c.model.variant);
  c.model.maxdisp = r.get<int64_t>("maxdisp", c.model.maxdisp);
  c.model.ratio = r.get<double>("ratio", c.model.ratio);
  try {
    c.model.validate();
  } catch (const Error& e) {
    throw Error(source + ": " + e.what());
  }
  c.seed = r.get<uint64_t>("seed", c.seed);
  c.rounds = r.get<int>("rounds", c.rounds);
  c.checkpoint_every = r.get<int64_t>("checkpoint_every", c.checkpoint_every);
  c.log_every = std::max<int64_t>(1, r.get<int64_t>("log_every", c.log_every));
  c.bf16 = r.get<bool>("bf16", c.bf16);
  if (c.rounds < 1) throw Error(source + ": rounds must be at least 1");
  if (!j.contains("stages") || !j["stages"].is_array() || j["stages"].empty()) {
    throw Error(source + ": 'stages' must be a non-empty array");
  }
  for (size_t i = 0; i < j["stages"].size(); ++i) {
    const Reader s(j["stages"][i], "stages[" + std::to_string(i) + "]", c.source);
    StageConfig st;
    st.name = s.get<std::string>("name", "stage" + std::to_string(i));
    const std::string kind = s.get<std::string>("kind", "supervised");
    if (kind != "supervised" && kind != "self_supervised") {
      throw Error(source + ": " + s.where("kind") + " must be supervised or self_supervised");
    }
    st.supervised = kind == "supervised";
    st.dataset = read_dataset(s.child("dataset"), base);
    st.epochs = s.get<int>("epochs", st.epochs);
    st.lr = s.get<double>("lr", st.lr);
    st.milestones = s.get<std::vector<int>>("milestones", {});
    st.gamma = s.get<double>("gamma", st.gamma);
    const auto crop = s.get<std::vector<int>>("crop", {st.crop_height, st.crop_width});
    if (crop.size() != 2 || crop[0] % 16 || crop[1] % 16 || crop[0] <= 0 || crop[1] <= 0) {
      throw Error(source + ": " + s.where("crop") + " must be [height, width], multiples of 16");
    }
    st.crop_height = crop[0];
    st.crop_width = crop[1];
    st.batch = s.get<int>("batch", st.batch);
    st.max_steps_per_epoch = s.get<int64_t>("max_steps_per_epoch", 0);
    if (st.epochs < 1 || st.batch < 1 || !(st.lr > 0)) {
      throw Error(source + ": " + s.where("epochs/batch/lr") + " must be positive");
    }
    st.loss = read_loss(s, st.supervised, c.model);
    c.stages.push_back(st);
  }
  if (j.contains("validation")) {
    const Reader v = r.child("validation");
    c.validate = true;
    c.validation = read_dataset(v.child("dataset"), base);
    c.validation_samples = v.get<int64_t>("samples", c.validation_samples);
  }
  return c;
}

TrainConfig read_train_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open training config");
  std::stringstream s;
  s << in.rdbuf();
  return parse_train_config(s.str(), path, std::filesystem::path(path).parent_path().string());
}

}  // namespace tristereo
