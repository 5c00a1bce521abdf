// `import tristereo`: the predictor, PFM files and the disparity metrics from Python (pybind11),
// on numpy arrays. The network runs without the GIL; tristereo's errors are tristereo.Error
// (a RuntimeError) with the command line's messages.

#include <fmt/format.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <optional>
#include <string>

#include "calib/calibration.h"
#include "classical/multi_view.h"
#include "core/disparity_range.h"
#include "core/error.h"
#include "core/image_limits.h"
#include "core/rig.h"
#include "core/threads.h"
#include "data/batch.h"
#include "data/datasets.h"
#include "data/image_io.h"
#include "data/pfm.h"
#include "infer/bundled_data.h"
#include "infer/cost_network_file.h"
#include "infer/disparity_method.h"
#include "infer/memory_estimate.h"
#include "infer/method_options.h"
#include "infer/network_loading.h"
#include "infer/network_method.h"
#include "infer/outputs.h"
#include "infer/predictor.h"
#include "infer/predictor_options.h"
#include "metrics/disparity_metrics.h"
#include "run/frame_prediction.h"

namespace py = pybind11;

namespace tristereo {
namespace {

// A view as the network takes it (CV_32FC3 RGB in [0, 1]) from an H x W or H x W x 3 array of
// uint8 (/ 255), uint16 (/ 65535) or float (as is). A C-contiguous float32 H x W x 3 array is
// used in place; other layouts are converted once.
// The H x W of an image array, from its shape alone (before any pixel is converted): each side
// within the matchers' limits (core/image_limits.h).
cv::Size array_size(const py::array& array, const char* name) {
  if (array.ndim() < 2) {
    throw py::value_error(std::string(name) + ": expected an image array, got " +
                          std::to_string(array.ndim()) + " dimension(s)");
  }
  const py::ssize_t h = array.shape(0), w = array.shape(1);
  if (h < 1 || w < 1) throw py::value_error(std::string(name) + ": empty image");
  if (h > kMaxImageSide || w > kMaxImageSide) {
    throw py::value_error(
        fmt::format("{}: {}x{} pixels; each side must lie in [1, {}] (OpenCV's "
                    "16-bit pixel coordinates in matching and rectification)",
                    name, w, h, kMaxImageSide));
  }
  return {static_cast<int>(w), static_cast<int>(h)};
}

// Converting an array of pixels that are not C-contiguous float32 allocates; where that fails
// pybind11 leaves a Python error (MemoryError) and an empty handle.
template <class Array>
Array converted(Array array) {
  if (!array) throw py::error_already_set();
  return array;
}

cv::Mat view_from_array(const py::array& array, const char* name) {
  if (array.ndim() != 2 && !(array.ndim() == 3 && array.shape(2) == 3)) {
    throw py::value_error(std::string(name) + ": expected an H x W or H x W x 3 array, got " +
                          std::to_string(array.ndim()) + " dimensions" +
                          (array.ndim() == 3
                               ? " with " + std::to_string(array.shape(2)) + " channels"
                               : std::string()));
  }
  const cv::Size size = array_size(array, name);
  double scale = 1.0;
  if (py::isinstance<py::array_t<uint8_t>>(array)) {
    scale = 1.0 / 255.0;
  } else if (py::isinstance<py::array_t<uint16_t>>(array)) {
    scale = 1.0 / 65535.0;
  } else if (!py::isinstance<py::array_t<float>>(array) &&
             !py::isinstance<py::array_t<double>>(array)) {
    throw py::type_error(std::string(name) + ": expected uint8, uint16 or float pixels, got " +
                         py::str(array.dtype()).cast<std::string>());
  }
  const auto floats =
      converted(py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(array));
  const int h = size.height, w = size.width;
  // The header shares the array's memory; the array outlives the prediction (it is an argument).
  cv::Mat wrapped(h, w, array.ndim() == 2 ? CV_32FC1 : CV_32FC3, const_cast<float*>(floats.data()));
  if (scale == 1.0) {  // float pixels: finite and in [0, 1], as documented
    cv::Point bad;
    if (!cv::checkRange(wrapped, true, &bad)) {
      throw py::value_error(
          fmt::format("{}: pixel (x {}, y {}) is not a finite number", name, bad.x, bad.y));
    }
    double lo = 0, hi = 0;
    cv::minMaxLoc(wrapped.reshape(1), &lo, &hi);
    if (lo < -1e-3 || hi > 1 + 1e-3) {
      throw py::value_error(fmt::format(
          "{}: float pixels must lie in [0, 1], these span {:g} .. {:g}{}", name, lo, hi,
          hi > 1.5 && hi <= 255.5 ? " (8-bit values? divide by 255, or pass uint8)" : ""));
    }
  }
  cv::Mat view;
  if (array.ndim() == 2) {
    cv::Mat three[] = {wrapped, wrapped, wrapped};
    cv::merge(three, 3, view);
    if (scale != 1.0) view *= scale;
  } else if (scale != 1.0) {
    wrapped.convertTo(view, CV_32FC3, scale);
  } else if (floats.ptr() == array.ptr()) {
    view = wrapped;  // no copy
  } else {
    view = wrapped.clone();  // `floats` is a temporary conversion
  }
  return view;
}

py::array_t<float> array_from_map(const cv::Mat& map) {
  CV_Assert(map.type() == CV_32FC1 && map.isContinuous());
  py::array_t<float> out({map.rows, map.cols});
  std::memcpy(out.mutable_data(), map.ptr<float>(), map.total() * sizeof(float));
  return out;
}

cv::Mat map_from_array(const py::array& array, const char* name) {
  if (array.ndim() != 2) throw py::value_error(std::string(name) + ": expected an H x W array");
  const cv::Size size = array_size(array, name);
  const auto f =
      converted(py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(array));
  return cv::Mat(size, CV_32FC1, const_cast<float*>(f.data())).clone();
}

RigGeometry rig_from_object(const py::object& rig) {
  if (py::isinstance<py::str>(rig)) return read_rig(rig.cast<std::string>());
  if (py::isinstance<py::dict>(rig)) {
    // JSON has no NaN nor infinity: said here, in the field's name, not as a parse error.
    for (const auto& [key, value] : rig.cast<py::dict>()) {
      if (py::isinstance<py::float_>(value) && !std::isfinite(value.cast<double>())) {
        throw py::value_error(fmt::format("rig: '{}' is {}: expected a finite number",
                                          py::str(key).cast<std::string>(),
                                          py::str(value).cast<std::string>()));
      }
    }
    const std::string text = py::module_::import("json").attr("dumps")(rig).cast<std::string>();
    return parse_rig(text, "rig");
  }
  throw py::type_error(
      "rig: expected a dict (focal_px, cx, cy, baseline_lm, baseline_lr) or the "
      "path of a rig.json");
}

struct PythonPrediction {
  py::array_t<float> disparity;
  py::object confidence = py::none();  // None for a method without one (sgbm)
  py::object depth = py::none();
};

// The sample of a prediction's views: a triple, or (no middle) a stereo pair. `peak_bytes` is
// the method's estimate on the views' pixels: with the conversion of the views (float RGB, and
// the float array of other pixel types on the way) it must fit `max_memory_mb`
// (memory_budget_bytes) before any pixel is converted.
Sample sample_from_arrays(const py::array& left, const std::optional<py::array>& middle,
                          const py::array& right,
                          const std::function<double(double pixels)>& peak_bytes,
                          double max_memory_mb, const char* what,
                          const std::optional<py::array>& top = std::nullopt) {
  if (top && middle) {
    throw py::value_error(std::string(what) +
                          ": top is an L-shaped rig's view, middle an in-line rig's: give one");
  }
  const cv::Size size = array_size(left, "left");
  for (const auto& [array, name] :
       {std::pair{&right, "right"}, std::pair{middle ? &*middle : &left, "middle"},
        std::pair{top ? &*top : &left, "top"}}) {
    if (array_size(*array, name) != size) {
      throw Error(fmt::format("left is {}x{}, {} is {}x{}: the views differ in size", size.width,
                              size.height, name, array->shape(1), array->shape(0)));
    }
  }
  const double pixels = static_cast<double>(size.area()), views = middle || top ? 3 : 2;
  check_memory(peak_bytes(pixels) + views * pixels * 3 * 2 * sizeof(float),
               memory_budget_bytes(max_memory_mb),
               fmt::format("{} on {}x{}", what, size.width, size.height),
               "give smaller images or a lower maxdisp");
  Sample s;
  s.id = "python";
  s.left = view_from_array(left, "left");
  s.right = view_from_array(right, "right");
  if (middle) {
    s.middle = view_from_array(*middle, "middle");
  } else if (top) {
    s.top = view_from_array(*top, "top");
  } else {
    s.make_pair();
  }
  return s;
}

// The rig of a call (None: none), checked against its images' size.
std::optional<RigGeometry> call_rig(const py::object& rig, cv::Size images) {
  std::optional<RigGeometry> geometry;
  if (!rig.is_none()) geometry = rig_from_object(rig);
  if (geometry) geometry->check_image(images.width, images.height, "rig");
  return geometry;
}

// What a prediction returns: its maps, and with a rig its depth.
PythonPrediction prediction_of(const cv::Mat& disparity, const cv::Mat& confidence,
                               const std::optional<RigGeometry>& geometry) {
  PythonPrediction p;
  p.disparity = array_from_map(disparity);
  if (!confidence.empty()) p.confidence = array_from_map(confidence);
  if (geometry) p.depth = array_from_map(depth_from_disparity(disparity, *geometry));
  return p;
}

// An image as stored (8 or 16 bit, grey or three channels; channel order kept) for the
// calibration and rectification, which work on pixels as they are.
cv::Mat stored_from_array(const py::array& array, const char* name) {
  const bool grey = array.ndim() == 2, colour = array.ndim() == 3 && array.shape(2) == 3;
  if (!grey && !colour) {
    throw py::value_error(std::string(name) + ": expected an H x W or H x W x 3 array");
  }
  int depth = -1;
  if (py::isinstance<py::array_t<uint8_t>>(array)) depth = CV_8U;
  if (py::isinstance<py::array_t<uint16_t>>(array)) depth = CV_16U;
  if (py::isinstance<py::array_t<float>>(array)) depth = CV_32F;
  if (depth < 0) {
    throw py::type_error(std::string(name) + ": expected uint8, uint16 or float32 pixels, got " +
                         py::str(array.dtype()).cast<std::string>());
  }
  const py::array c = converted(py::array::ensure(array, py::array::c_style));
  return cv::Mat(static_cast<int>(c.shape(0)), static_cast<int>(c.shape(1)),
                 CV_MAKETYPE(depth, grey ? 1 : 3), const_cast<void*>(c.data()))
      .clone();
}

py::array array_from_stored(const cv::Mat& image) {
  CV_Assert(image.isContinuous());
  std::vector<py::ssize_t> shape{image.rows, image.cols};
  if (image.channels() == 3) shape.push_back(3);
  const py::dtype dtype = image.depth() == CV_8U    ? py::dtype::of<uint8_t>()
                          : image.depth() == CV_16U ? py::dtype::of<uint16_t>()
                                                    : py::dtype::of<float>();
  py::array out(dtype, shape);
  std::memcpy(out.mutable_data(), image.data, image.total() * image.elemSize());
  return out;
}

std::vector<cv::Mat> stored_list(const std::vector<py::array>& arrays, const char* name) {
  std::vector<cv::Mat> out;
  for (size_t i = 0; i < arrays.size(); ++i) {
    out.push_back(
        stored_from_array(arrays[i], (std::string(name) + "[" + std::to_string(i) + "]").c_str()));
  }
  return out;
}

// The rig description as a dict, the fields of rig.json (parsed back by rig_from_object).
py::dict rig_dict(const RigGeometry& g) {
  return py::module_::import("json").attr("loads")(rig_json(g));
}

// calibrate(left, middle, right, ...) on lists of images (an L-shaped rig: top= instead of
// middle): (calibration, report).
py::tuple calibrate(const std::vector<py::array>& left,
                    const std::optional<std::vector<py::array>>& middle,
                    const std::vector<py::array>& right, std::pair<int, int> board, double square,
                    int min_views, double max_angle,
                    const std::optional<std::vector<py::array>>& top) {
  if (middle.has_value() == top.has_value()) {
    throw Error("calibrate: give middle (a rig in line) or top (an L-shaped rig), one of them");
  }
  CalibrationOptions o;
  o.board = cv::Size(board.first, board.second);
  o.square = square;
  o.min_views = min_views;
  o.max_collinearity_degrees = max_angle;
  o.layout = top ? RigLayout::kLShaped : RigLayout::kInline;
  o.validate();
  const std::vector<cv::Mat> l = stored_list(left, "left"),
                             m = top ? stored_list(*top, "top") : stored_list(*middle, "middle"),
                             r = stored_list(right, "right");
  CalibrationReport report;
  TrinocularCalibration c;
  {
    py::gil_scoped_release release;
    c = calibrate_trinocular(l, m, r, o, &report);
  }
  py::dict rep;
  rep["used"] = report.used;
  rep["rejected"] = report.rejected;
  rep["vertical_median_px"] = report.vertical_median;
  rep["vertical_p95_px"] = report.vertical_p95;
  if (top) {
    rep["column_median_px"] = report.column_median;
    rep["column_p95_px"] = report.column_p95;
  }
  rep["angle_degrees"] = report.angle_degrees;
  rep["middle_off_line_m"] = report.middle_off_line_m;
  return py::make_tuple(c, rep);
}

// A keyword's value as the text a setting of a table (infer/setting_option.h) reads: a bool, a
// number or a str; a TypeError naming the keyword otherwise.
std::string option_text(const py::handle& value, const std::string& name) {
  if (py::isinstance<py::bool_>(value)) return switch_text(value.cast<bool>());
  if (py::isinstance<py::int_>(value)) return std::to_string(value.cast<int64_t>());
  if (py::isinstance<py::float_>(value)) return fmt::format("{}", value.cast<double>());
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  throw py::type_error(name + ": expected a bool, a number or a str, not " +
                       py::str(value.get_type().attr("__name__")).cast<std::string>());
}

// Each keyword of `options` set by its row of `rows` (a settings table, infer/setting_option.h);
// an unknown keyword a TypeError listing the settings, a bad value the row's Error.
template <class Settings>
void apply_keywords(const std::vector<SettingOption<Settings>>& rows, const py::kwargs& options,
                    const std::string& who, Settings& settings) {
  for (const auto& [key, value] : options) {
    const std::string name = py::cast<std::string>(key);
    const SettingOption<Settings>* row = nullptr;
    try {
      row = &find_setting(rows, name, who + ": keyword " + name);
    } catch (const Error& e) {
      throw py::type_error(e.what());
    }
    row->set(settings, option_text(value, name), name);
  }
}

// A table's rows, as tristereo.matcher_options() and predictor_options() list them.
template <class Settings>
py::list settings_list(const std::vector<SettingOption<Settings>>& rows, const Settings& defaults) {
  py::list out;
  for (const SettingOption<Settings>& o : rows) {
    py::dict d;
    d["name"] = o.name;
    d["takes"] = o.takes;
    d["default"] = o.text(defaults);
    d["help"] = o.help;
    out.append(d);
  }
  return out;
}

// A constructor's help: its own arguments, then every setting of the table, as infer's --help
// gives them.
template <class Settings>
std::string arguments_help(std::string own, const std::vector<SettingOption<Settings>>& rows,
                           const Settings& defaults) {
  for (const SettingOption<Settings>& o : rows) {
    own += fmt::format("\n  {} ({}; default {}): {}", o.name, o.takes, o.text(defaults), o.help);
  }
  return own;
}

// One network, its precision and settings; predictions from any number of threads at once (the
// geometry and the batch-norm statistics are each call's own, nothing in the network changes).
class PythonPredictor {
 public:
  // `options`: the settings of infer/predictor_options.h's table, by their names.
  PythonPredictor(const std::optional<std::string>& weights, const std::string& precision,
                  int threads, std::optional<int64_t> maxdisp, const std::string& batch_norm,
                  const std::optional<std::string>& pair_weights, const std::string& hints,
                  double max_memory_mb, const py::kwargs& options)
      : weights_(weights ? *weights : bundled_weights_path()),
        pair_weights_(pair_weights_for(weights.value_or(""), pair_weights.value_or(""))),
        l_shaped_weights_(l_shaped_weights_for(weights.value_or(""))),
        precision_(parse_precision(precision)) {
    check_thread_count(threads, "threads");
    if (maxdisp && *maxdisp <= 0)
      throw py::value_error("maxdisp must be a positive multiple of 16");
    settings_ = front_end_predictor_settings();
    apply_keywords(predictor_options(), options, "Predictor", settings_);
    settings_.hints.source = parse_hint_source(hints);
    settings_.max_memory_mb = max_memory_mb;
    settings_ = settings_.loaded();
    settings_.validate();
    at::set_num_threads(threads);
    set_tool_threads(threads);
    // Both networks alike: the file's config, then maxdisp and the batch-norm statistics.
    const BatchNormStatistics statistics = parse_batch_norm_statistics(batch_norm);
    const int64_t range = maxdisp.value_or(0);
    TriStereoNet net = load_inference_network(weights_, range, statistics);
    // The deployments' networks, shared by both Predictors and loaded once; the pair weights now
    // (a bad file is the constructor's error), the L-shaped ones by the first L-shaped call.
    const DeploymentNetworks deployments =
        deployment_networks(weights.value_or(""), pair_weights.value_or(""),
                            [range, statistics](const std::string& path, const char*) {
                              return load_inference_network(path, range, statistics);
                            });
    if (deployments.pair) deployments.pair();
    // One Predictor for every call (each carries its rig), and one beside it for calls that give
    // their own hints; both share the networks.
    PredictorSettings own_hints = settings_;
    own_hints.hints.source = HintSource::kSample;
    predictor_ = std::make_unique<Predictor>(net, precision_, settings_, deployments);
    with_hints_ = std::make_unique<Predictor>(net, precision_, own_hints, deployments);
  }

  PythonPrediction predict(const py::array& left, const std::optional<py::array>& middle,
                           const py::array& right, const py::object& rig,
                           const std::optional<py::array>& hints,
                           const std::optional<py::array>& top) {
    const int64_t range = maxdisp();
    Sample s = sample_from_arrays(
        left, middle, right, [&](double pixels) { return network_peak_bytes(pixels, range); },
        settings_.max_memory_mb, "Predictor.predict", top);
    if (hints) {
      s.hints = map_from_array(*hints, "hints");
      check_same_size(s.left, "left", s.hints, "hints");
    }
    const std::optional<RigGeometry> geometry = call_rig(rig, s.left.size());
    if (geometry) s.rig_ratio = geometry->ratio();
    Predictor& predictor = hints ? *with_hints_ : *predictor_;
    cv::Mat disparity, confidence;
    {
      py::gil_scoped_release release;
      // Ctrl-C ends the prediction at the next stage (the signal is Python's to handle).
      disparity = predictor.predict(s, nullptr, &confidence, [] {
        py::gil_scoped_acquire gil;
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      });
    }
    return prediction_of(disparity, confidence, geometry);
  }

  const std::string& weights() const { return weights_; }
  const std::string& pair_weights() const { return pair_weights_; }
  const std::string& l_shaped_weights() const { return l_shaped_weights_; }
  int64_t maxdisp() const { return predictor_->net().config().maxdisp; }
  double ratio() const { return predictor_->net().config().ratio; }
  std::string variant() const { return predictor_->net().config().variant; }

 private:
  std::string weights_, pair_weights_, l_shaped_weights_;  // "": the main weights
  Precision precision_;
  PredictorSettings settings_;  // of every prediction
  std::unique_ptr<Predictor> predictor_, with_hints_;
};

// A classical matcher as `tristereo infer --method` runs it: one MethodSettings through the one
// seam (make_disparity_method). Calls may run from several threads at once.
class PythonMatcher {
 public:
  // `options`: the settings of infer/method_options.h's table, by their names.
  PythonMatcher(const std::string& method, int maxdisp, double ratio, int threads,
                double max_memory_mb, const py::kwargs& options)
      : ratio_(ratio) {
    const std::vector<std::string> names = method_names();
    const bool known = std::find(names.begin(), names.end(), method) != names.end();
    if (!known || !method_info(parse_method(method)).classical) {
      throw py::value_error("Matcher: method '" + method + "': expected " +
                            method_names_text(true) +
                            (known ? " (the network is tristereo.Predictor)" : ""));
    }
    check_thread_count(threads, "threads");
    if (maxdisp < 16) throw py::value_error("maxdisp must be at least 16 (wide-scale px)");
    if (!classical_rig_ratio_in_range(ratio)) {
      throw py::value_error(fmt::format("Matcher: ratio must be in [1/16, 16], got {}", ratio));
    }
    settings_ = front_end_method_settings();
    settings_.method = parse_method(method);
    settings_.range = maxdisp;
    settings_.max_memory_mb = max_memory_mb;
    apply_keywords(method_options(), options, "Matcher", settings_);
    settings_ = settings_.loaded();
    settings_.validate();
    at::set_num_threads(threads);
    set_tool_threads(threads);
    method_ = make_disparity_method(
        settings_, []() -> std::unique_ptr<DisparityMethod> { return nullptr; });  // never asked
  }

  PythonPrediction match(const py::array& left, const std::optional<py::array>& middle,
                         const py::array& right, const py::object& rig,
                         const std::optional<py::array>& top) {
    const int range = static_cast<int>(std::ceil(settings_.range / 16)) * 16;
    Sample s = sample_from_arrays(
        left, middle, right, [&](double pixels) { return settings_.peak_bytes(pixels, range); },
        settings_.max_memory_mb, "Matcher.match", top);
    const std::optional<RigGeometry> geometry = call_rig(rig, s.left.size());
    FramePrediction p;
    {
      py::gil_scoped_release release;
      p = predict_frame(*method_, s, geometry ? &*geometry : nullptr, "rig", ratio_, 0);
    }
    return prediction_of(p.disparity, p.confidence, geometry);
  }

  // The reference against any number of views (multi-view tri-sgm): (image, axis, share) each.
  PythonPrediction match_views(const py::array& reference, const py::sequence& views) {
    if (settings_.method != MethodKind::kTriSgm) {
      throw py::value_error("Matcher.match_views: only tri-sgm matches more than one pair");
    }
    const int range = static_cast<int>(std::ceil(settings_.range / 16)) * 16;
    const cv::Size size = array_size(reference, "reference");
    std::vector<double> shares;
    std::vector<MatchedView> matched;
    for (size_t i = 0; i < views.size(); ++i) {
      const std::string name = fmt::format("views[{}]", i);
      const py::object item = views[i];
      if (!py::isinstance<py::sequence>(item) || py::len(item) != 3) {
        throw py::value_error(name + ": expected (image, axis, share)");
      }
      const auto view = item.cast<py::sequence>();
      MatchedView v;
      v.image = view_from_array(view[0].cast<py::array>(), name.c_str());
      v.axis = parse_view_axis(view[1].cast<std::string>());
      v.share = view[2].cast<double>();
      shares.push_back(v.share);
      matched.push_back(v);
    }
    const TriSgmOptions& t = settings_.tri_sgm;
    const int channels =
        t.cost_network && t.cost == TriSgmCost::kLearned ? t.cost_network->channels() : 0;
    check_memory(multi_view_peak_bytes(size.area(), range, shares, channels),
                 memory_budget_bytes(settings_.max_memory_mb),
                 fmt::format("Matcher.match_views on {}x{} with {} views", size.width, size.height,
                             matched.size()),
                 "give smaller images, fewer views or a lower maxdisp");
    const cv::Mat ref = view_from_array(reference, "reference");
    TriSgmOptions o = t;
    o.maxdisp = range;
    o.threads = tool_threads();
    TriSgmResult r;
    {
      py::gil_scoped_release release;
      r = multi_view_sgm(ref, matched, o);
    }
    return prediction_of(r.disparity, r.confidence, std::nullopt);
  }

  std::string method() const { return method_name(settings_.method); }
  int maxdisp() const { return static_cast<int>(settings_.range); }
  double ratio() const { return ratio_; }

 private:
  MethodSettings settings_;
  double ratio_;                             // the rig of calls that name none
  std::unique_ptr<DisparityMethod> method_;  // built once; each call carries its rig
};

// A dataset as `tristereo infer --list` / `--frames` reads it (data/datasets.h), for a driver that
// hands its samples out one by one (tristereo_cluster): a sample's views are read when asked for.
class PythonDataset {
 public:
  PythonDataset(const std::string& kind, const std::string& root, const std::string& list) {
    DatasetOptions d;
    d.kind = kind;
    d.root = root;
    d.list = list;
    data_ = make_dataset(d);
  }
  size_t size() const { return data_->size(); }
  // id, left, middle (None for a stereo pair), right: float32 H x W x 3 RGB in [0, 1], which
  // Predictor.predict and Matcher.match take as they are.
  py::dict sample(size_t index) const {
    if (index >= data_->size()) {
      throw py::index_error(fmt::format("sample {} of a dataset of {}", index, data_->size()));
    }
    Sample s;
    {
      py::gil_scoped_release release;
      s = data_->get(index);
    }
    py::dict d;
    d["id"] = s.id;
    d["left"] = array_from_stored(s.left);
    d["middle"] = s.binocular ? py::object(py::none()) : py::object(array_from_stored(s.middle));
    d["right"] = array_from_stored(s.right);
    return d;
  }

 private:
  std::unique_ptr<Dataset> data_;
};

// The files `tristereo infer` writes for a prediction, into `folder`; earlier outputs there
// that this one does not write are removed, as infer removes them.
std::vector<std::string> write_outputs(const std::string& folder, const PythonPrediction& p,
                                       const py::array& left, double maxdisp,
                                       const py::object& rig) {
  const cv::Mat view = view_from_array(left, "left");
  const cv::Mat disparity = map_from_array(p.disparity, "disparity");
  check_same_size(view, "left", disparity, "disparity");
  cv::Mat confidence;
  if (!p.confidence.is_none()) confidence = map_from_array(p.confidence, "confidence");
  const std::optional<RigGeometry> geometry = call_rig(rig, view.size());
  if (!(maxdisp > 0 && std::isfinite(maxdisp))) {  // the top of the colour map
    throw py::value_error(fmt::format("maxdisp: {:g}; expected a positive number", maxdisp));
  }
  OutputOptions options;
  options.color_max = maxdisp;
  py::gil_scoped_release release;
  std::vector<std::string> written = write_prediction(
      folder, view, disparity, geometry ? &*geometry : nullptr, options, confidence);
  remove_stale_outputs(folder, written);
  return written;
}

py::dict metrics(const py::array& prediction, const py::array& ground_truth,
                 const std::optional<py::array>& valid, double maxdisp) {
  const cv::Mat pred = map_from_array(prediction, "prediction");
  const cv::Mat gt = map_from_array(ground_truth, "ground_truth");
  if (pred.size() != gt.size()) throw py::value_error("prediction and ground_truth differ in size");
  cv::Mat mask = cv::Mat::ones(gt.size(), CV_32FC1);
  if (valid) {
    mask = map_from_array(*valid, "valid");
    if (mask.size() != gt.size()) throw py::value_error("valid and ground_truth differ in size");
  }
  const DisparityMetrics m = finalize(
      measure_disparity(map_to_tensor(pred), map_to_tensor(gt), map_to_tensor(mask) > 0, maxdisp)
          .all);
  py::dict d;
  d["pixels"] = m.pixels;
  d["epe"] = m.epe;
  d["d1"] = m.d1;
  d["px1"] = m.px1;
  d["mre"] = m.mre;
  d["pxre1"] = m.pxre1;
  d["bad2"] = m.bad2;
  d["gross"] = m.gross;
  return d;
}

// tristereo::Error as tristereo.Error (a RuntimeError).
void bind_errors(py::module_& m) {
  static py::exception<Error> error(m, "Error", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      error(e.what());
    }
  });
}

// Prediction: what Predictor.predict and Matcher.match return.
void bind_prediction(py::module_& m) {
  py::class_<PythonPrediction>(
      m, "Prediction",
      "disparity (wide scale, px), confidence in [0, 1] (None for sgbm), depth (m, "
      "with a rig; else None): float32 H x W arrays")
      .def_readonly("disparity", &PythonPrediction::disparity)
      .def_readonly("confidence", &PythonPrediction::confidence)
      .def_readonly("depth", &PythonPrediction::depth);
}

// Predictor(...)'s arguments, as its docstring: its own, then every setting of the table.
const std::string& predictor_arguments() {
  static const std::string text = arguments_help(
      "precision: fp32, bf16 or auto; maxdisp: a multiple of 16 (default: the weights' own); "
      "batch_norm: input (each image's own statistics) or running; pair_weights: what runs "
      "stereo pairs, as tristereo infer --pair-weights (None: the bundled pair weights when "
      "weights is None, else weights; 'none': weights); hints: what guides the network's cost "
      "volumes, tri-sgm (the default, as the bundled weights were trained: its pixels of at "
      "least hint_min_confidence) or none, as tristereo infer --hints (predict's hints array "
      "overrides it); max_memory_mb: a prediction whose estimated peak exceeds it is refused "
      "before allocating (0: what the machine has free), as --max-memory; and by keyword, as "
      "tristereo infer's options of the same names (tristereo.predictor_options()):",
      predictor_options(), front_end_predictor_settings());
  return text;
}

// Predictor: the network's pipeline, as tristereo infer runs it.
void bind_predictor(py::module_& m) {
  py::class_<PythonPredictor>(m, "Predictor",
                              "TriStereoNet with its weights (default: the bundled ones)")
      .def(py::init<const std::optional<std::string>&, const std::string&, int,
                    std::optional<int64_t>, const std::string&, const std::optional<std::string>&,
                    const std::string&, double, const py::kwargs&>(),
           py::arg("weights") = py::none(), py::arg("precision") = "auto", py::arg("threads") = 2,
           py::arg("maxdisp") = py::none(), py::arg("batch_norm") = "input",
           py::arg("pair_weights") = py::none(), py::arg("hints") = std::string(kDefaultHints),
           py::arg("max_memory_mb") = PredictorSettings{}.max_memory_mb,
           predictor_arguments().c_str())
      .def("predict", &PythonPredictor::predict, py::arg("left"), py::arg("middle") = py::none(),
           py::arg("right"), py::arg("rig") = py::none(), py::arg("hints") = py::none(),
           py::arg("top") = py::none(),
           "images: H x W x 3 (RGB) or H x W arrays of uint8, uint16 or float in [0, 1]; without "
           "middle, a stereo pair (ratio 1); top in middle's place: an L-shaped rig's Top view "
           "(above left, at b_LR / ratio; its pair matched along columns). rig: dict or rig.json "
           "path (gives the ratio and "
           "depth). hints: an H x W array of sparse disparities on the left view (wide scale, px; "
           "0 = none), e.g. a LiDAR projected into it, that guide the network. Runs without the "
           "GIL.")
      .def_property_readonly("weights", &PythonPredictor::weights)
      .def_property_readonly("pair_weights", &PythonPredictor::pair_weights)
      .def_property_readonly("l_shaped_weights", &PythonPredictor::l_shaped_weights)
      .def_property_readonly("maxdisp", &PythonPredictor::maxdisp)
      .def_property_readonly("ratio", &PythonPredictor::ratio)
      .def_property_readonly("variant", &PythonPredictor::variant);
}

// The Matcher's arguments for help(): its own, then every setting of the table, as infer's
// --help gives them.
const std::string& matcher_arguments() {
  static const std::string text = arguments_help(
      "method: tri-sgm | sgbm; maxdisp: the search [0, maxdisp) on the wide scale (rounded up "
      "to 16); ratio: b_LR / b_LM where a call gives no rig; max_memory_mb: refuse a call "
      "whose estimated peak exceeds it (0: what the machine has free); and by keyword, as "
      "tristereo infer's options of the same names (tristereo.matcher_options()):",
      method_options(), front_end_method_settings());
  return text;
}

// Matcher: the classical matchers, as tristereo infer --method runs them.
void bind_matcher(py::module_& m) {
  py::class_<PythonMatcher>(m, "Matcher",
                            "a classical matcher, as tristereo infer --method runs it: tri-sgm "
                            "(multi-baseline semi-global matching of all three views, with a "
                            "confidence) or sgbm (OpenCV's StereoSGBM on one pair)")
      .def(py::init<const std::string&, int, double, int, double, const py::kwargs&>(),
           py::arg("method") = std::string(method_name(kDefaultMethod)),
           py::arg("maxdisp") = kDefaultMaxdisp, py::arg("ratio") = 2.0, py::arg("threads") = 2,
           py::arg("max_memory_mb") = 0.0, matcher_arguments().c_str())
      .def("match", &PythonMatcher::match, py::arg("left"), py::arg("middle") = py::none(),
           py::arg("right"), py::arg("rig") = py::none(), py::arg("top") = py::none(),
           "images as Predictor.predict takes them; without middle, a stereo pair (its one pair); "
           "top in middle's place: an L-shaped rig's Top view. "
           "rig: dict or rig.json path (gives the ratio and depth). Returns a Prediction "
           "(confidence None for sgbm). Runs without the GIL.")
      .def("match_views", &PythonMatcher::match_views, py::arg("reference"), py::arg("views"),
           "tri-sgm of the reference against any number of views, each (image, axis, share): "
           "axis 'horizontal' or 'vertical', share the view's baseline over the disparity's "
           "(the reference's pixel p is seen at p - share * d along the axis: > 0 right of or "
           "below the reference, < 0 left of or above it; a Top camera above the reference has "
           "a negative vertical share). Disparities on the share-1 baseline's scale. Runs "
           "without the GIL.")
      .def_property_readonly("method", &PythonMatcher::method)
      .def_property_readonly("maxdisp", &PythonMatcher::maxdisp)
      .def_property_readonly("ratio", &PythonMatcher::ratio);
}

// Calibration, Rectifier and calibrate: a rig's calibration and rectification.
void bind_calibration(py::module_& m) {
  py::class_<TrinocularCalibration>(m, "Calibration",
                                    "a trinocular rig's calibration and collinear rectification "
                                    "(tristereo calibrate's calib.yaml)")
      .def_static("read", &read_calibration, py::arg("path"))
      .def(
          "write",
          [](const TrinocularCalibration& c, const std::string& path) {
            write_calibration(path, c);
          },
          py::arg("path"))
      .def_readonly("ratio", &TrinocularCalibration::ratio)
      .def_readonly("views", &TrinocularCalibration::views)
      .def_property_readonly(
          "layout", [](const TrinocularCalibration& c) { return rig_layout_name(c.layout); },
          "inline or l-shaped (view 1 is Top)")
      .def_property_readonly("image_size",
                             [](const TrinocularCalibration& c) {
                               return std::make_pair(c.image_size.width, c.image_size.height);
                             })
      .def_property_readonly("camera_rms",
                             [](const TrinocularCalibration& c) {
                               return std::vector<double>(c.camera_rms, c.camera_rms + 3);
                             })
      .def_property_readonly("stereo_rms",
                             [](const TrinocularCalibration& c) {
                               return std::vector<double>(c.stereo_rms, c.stereo_rms + 2);
                             })
      .def_property_readonly(
          "rig", [](const TrinocularCalibration& c) { return rig_dict(c.rig()); },
          "the rectified rig (a dict for Predictor.predict's rig)");

  py::class_<Rectifier>(m, "Rectifier", "maps raw views into the calibration's rectified frame")
      .def(py::init<const TrinocularCalibration&>(), py::arg("calibration"))
      .def(
          "rectify",
          [](const Rectifier& r, const py::array& image, int view) {
            if (view < 0 || view > 2)
              throw py::value_error("view: 0 (left), 1 (middle or top), 2 (right)");
            const cv::Mat raw = stored_from_array(image, "image");
            cv::Mat out;
            {
              py::gil_scoped_release release;
              out = r.rectify(raw, view);
            }
            return array_from_stored(out);
          },
          py::arg("image"), py::arg("view"),
          "the rectified image, of the input's type; view 0 left, 1 middle (an L-shaped "
          "calibration's top), 2 right");

  m.def("calibrate", &calibrate, py::arg("left"), py::arg("middle") = py::none(), py::arg("right"),
        py::arg("board") = std::make_pair(9, 6), py::arg("square") = 0.03, py::arg("min_views") = 5,
        py::arg("max_angle") = 3.0, py::arg("top") = py::none(),
        "calibrates a trinocular rig from chessboard images seen at the same moments (lists of "
        "arrays, matched by order; board = inner corners (columns, rows), square in metres), as "
        "tristereo calibrate: in line (middle=) or L-shaped (top=: Top above Left); returns "
        "(Calibration, report dict)");
}

// read_pfm, write_pfm and metrics.
void bind_files_and_metrics(py::module_& m) {
  py::class_<PythonDataset>(m, "Dataset",
                            "the samples of a dataset as tristereo infer reads them: kind frames "
                            "(root/left, root/middle, root/right) or a list's layout (carla, "
                            "kitti, eisats, middlebury, with list relative to root)")
      .def(py::init<const std::string&, const std::string&, const std::string&>(), py::arg("kind"),
           py::arg("root"), py::arg("list") = "")
      .def("__len__", &PythonDataset::size)
      .def("sample", &PythonDataset::sample, py::arg("index"),
           "dict of id, left, middle (None for a pair), right: float32 H x W x 3 RGB arrays");
  m.def("write_outputs", &write_outputs, py::arg("folder"), py::arg("prediction"), py::arg("left"),
        py::arg("maxdisp"), py::arg("rig") = py::none(),
        "writes what tristereo infer writes for a prediction into folder (disparity.pfm, .png, "
        "disparity_color.png up to maxdisp, confidence.pfm, with a rig depth.pfm and "
        "points.ply); returns the files");
  m.def(
      "read_pfm", [](const std::string& path) { return array_from_map(read_pfm(path)); },
      py::arg("path"), "a one-channel PFM file as a float32 H x W array");
  m.def(
      "write_pfm",
      [](const std::string& path, const py::array& map) {
        write_pfm(path, map_from_array(map, "map"));
      },
      py::arg("path"), py::arg("map"), "writes a float32 H x W array as a one-channel PFM file");
  m.def("metrics", &metrics, py::arg("prediction"), py::arg("ground_truth"),
        py::arg("valid") = py::none(), py::arg("maxdisp") = static_cast<double>(kDefaultMaxdisp),
        "EPE, D1 (%), px-1 (%), MRE, px-re-1 (%), bad-2 (%) and gross (%, errors over 20 px: "
        "blobs of another surface) over valid pixels with 0 < d_gt < maxdisp, as tristereo "
        "eval");
  m.def(
      "matcher_options",
      [] { return settings_list(method_options(), front_end_method_settings()); },
      "the settings tristereo.Matcher takes by keyword, as tristereo infer takes them "
      "(--name-with-dashes) and the ROS node (~name), in order: {name, takes, default (as "
      "text), help}");
  m.def(
      "predictor_options",
      [] { return settings_list(predictor_options(), front_end_predictor_settings()); },
      "the settings tristereo.Predictor takes by keyword, as tristereo infer takes them "
      "(--name-with-dashes) and the ROS node (~name), in order: {name, takes, default (as "
      "text), help}");
  m.def(
      "methods",
      [] {
        py::list out;
        for (const MethodInfo& info : method_registry()) {
          py::dict d;
          d["name"] = info.name;
          d["label"] = info.label;
          d["classical"] = info.classical;
          d["has_confidence"] = info.has_confidence;
          out.append(d);
        }
        return out;
      },
      "the methods tristereo infer --method names, in order: {name, label, classical (a "
      "tristereo.Matcher; otherwise the network, a tristereo.Predictor), has_confidence}");
}

}  // namespace
}  // namespace tristereo

PYBIND11_MODULE(tristereo, m) {
  using namespace tristereo;
  m.doc() =
      "tristereo: dense disparity, depth and confidence from a trinocular (or binocular) rig with "
      "TriStereoNet";
  bind_errors(m);
  bind_prediction(m);
  bind_predictor(m);
  bind_matcher(m);
  bind_calibration(m);
  bind_files_and_metrics(m);
}
