#include "train/train_config.h"

#include <fmt/format.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <type_traits>
#include <vector>

#include "core/error.h"
#include "core/file_util.h"
#include "core/json_text.h"
#include "data/augment.h"
#include "data/list_file.h"

namespace tristereo {

namespace {

using nlohmann::json;

template <typename T>
struct is_vector : std::false_type {};
template <typename T>
struct is_vector<std::vector<T>> : std::true_type {};

// Whether a JSON value converts to T exactly: booleans to bool, integers within T's range to
// integral types, finite numbers to floating types; other types are left to nlohmann's checks.
template <typename T>
bool fits_type(const json& v) {
  if constexpr (std::is_same_v<T, bool>) {
    return v.is_boolean();
  } else if constexpr (std::is_integral_v<T>) {
    if (v.is_number_unsigned()) {
      return v.get<uint64_t>() <= static_cast<uint64_t>(std::numeric_limits<T>::max());
    }
    if (!v.is_number_integer()) return false;
    const int64_t x = v.get<int64_t>();
    if constexpr (std::is_unsigned_v<T>) {
      return x >= 0 && static_cast<uint64_t>(x) <= std::numeric_limits<T>::max();
    } else {
      return x >= std::numeric_limits<T>::min() && x <= std::numeric_limits<T>::max();
    }
  } else if constexpr (std::is_floating_point_v<T>) {
    return v.is_number() && std::isfinite(v.get<double>());
  } else {
    return true;
  }
}

class Reader {
 public:
  Reader(const json& j, std::string path, const std::string& source)
      : j_(j), path_(std::move(path)), source_(source) {}

  template <typename T>
  T get(const std::string& key, T fallback) const {
    if (!j_.contains(key)) return fallback;
    const json& v = j_.at(key);
    // nlohmann converts a number to any arithmetic type by a cast: 1e300 to int is undefined
    // behaviour, 2.5 epochs silently 2. Numbers must fit the type they are read as.
    bool fits = true;
    if constexpr (is_vector<T>::value) {
      fits = v.is_array();
      for (const json& e : v) fits = fits && fits_type<typename T::value_type>(e);
    } else {
      fits = fits_type<T>(v);
    }
    try {
      if (fits) return v.get<T>();
    } catch (const json::exception&) {
    }
    throw Error(source_ + ": " + where(key) + " has the wrong type or is out of range (" +
                v.dump() + ")");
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
  // Unknown keys are errors that name them (a typo would otherwise be ignored silently).
  void only(std::initializer_list<const char*> known) const {
    for (const auto& [key, value] : j_.items()) {
      if (key == "comment") continue;
      bool ok = false;
      for (const char* k : known) ok = ok || key == k;
      if (!ok) {
        std::string list;
        for (const char* k : known) list += std::string(list.empty() ? "" : ", ") + k;
        throw Error(source_ + ": unknown key " + where(key) + " (known here: " + list + ")");
      }
    }
  }
  std::string where(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }
  const std::string& path() const { return path_; }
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

ValidationSelect read_validation_select(const Reader& v, bool pair) {
  const std::string s = v.get<std::string>("select", "mean");
  if (s == "mean") return ValidationSelect::kMean;
  if (s == "trinocular") return ValidationSelect::kTrinocular;
  if (s != "pair") {
    throw Error(v.source() + ": " + v.where("select") + " '" + s +
                "' is none of mean, trinocular, pair");
  }
  if (!pair) throw Error(v.source() + ": " + v.where("select") + " 'pair' needs \"pair\": true");
  return ValidationSelect::kPair;
}

ProxyLabelOptions read_proxy_labels(const Reader& r, double ratio) {
  r.only({"min_confidence", "maxdisp", "p1", "uniqueness"});
  ProxyLabelOptions p;
  p.min_confidence = r.get<double>("min_confidence", p.min_confidence);
  p.maxdisp = r.get<int>("maxdisp", p.maxdisp);
  p.p1 = r.get<int>("p1", p.p1);
  p.uniqueness = r.get<double>("uniqueness", p.uniqueness);
  p.ratio = ratio;
  try {
    p.validate();
  } catch (const Error& e) {
    throw Error(r.source() + ": " + r.path() + ": " + e.what());
  }
  return p;
}

// `ratio`: the recipe's, the geometry of proxy labels.
DatasetSpec read_dataset(const Reader& r, const std::string& base, double ratio) {
  DatasetSpec d;
  const std::string kind = r.required<std::string>("kind");
  if (kind == "synthetic") {
    r.only({"kind", "count", "height", "width", "seed", "ratio", "focal", "family", "layout",
            "baseline"});
    d.synthetic = true;
    d.count = r.required<int64_t>("count");
    if (d.count <= 0) throw Error(r.source() + ": " + r.where("count") + " must be positive");
    d.synth.height = r.get<int>("height", d.synth.height);
    d.synth.width = r.get<int>("width", d.synth.width);
    d.synth.seed = r.get<uint64_t>("seed", d.synth.seed);
    d.synth.ratio = r.get<double>("ratio", d.synth.ratio);
    d.synth.focal = r.get<double>("focal", d.synth.focal);
    d.synth.family = r.get<std::string>("family", d.synth.family);
    d.synth.baseline = r.get<double>("baseline", d.synth.baseline);
    if (r.has("layout")) {
      try {
        d.synth.layout = parse_rig_layout(r.get<std::string>("layout", ""));
      } catch (const Error& e) {
        throw Error(r.source() + ": " + r.where("layout") + ": " + e.what());
      }
    }
    d.synth.threads = 1;  // the trainer parallelises the network
    try {
      d.synth.validate();
    } catch (const Error& e) {
      throw Error(r.source() + ": " + r.where("kind") + ": " + e.what());
    }
    return d;
  }
  r.only({"kind", "root", "list", "sets", "triples", "middlebury_scale", "pattern", "views",
          "proxy_labels"});
  if (r.has("proxy_labels")) {
    d.proxy = true;
    d.proxy_labels = read_proxy_labels(r.child("proxy_labels"), ratio);
  }
  d.files.kind = kind;
  d.files.root = resolve(r.required<std::string>("root"), base);
  d.files.sets = r.get<std::vector<std::string>>("sets", {});
  d.files.triples = r.get<std::string>("triples", d.files.triples);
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
    lr.only({"lambda_d", "lambda_p", "lambda_s", "huber_delta", "alpha", "photometric_views",
             "output_weights"});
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

AugmentOptions read_augment(const Reader& r) {
  r.only({"scale", "gain", "gamma", "color", "noise", "blur", "asymmetric", "vertical_shift",
          "occlusion", "blank_crops"});
  AugmentOptions a;
  const auto scale = r.get<std::vector<double>>("scale", {a.scale_min, a.scale_max});
  if (scale.size() != 2) throw Error(r.source() + ": " + r.where("scale") + " must be [min, max]");
  a.scale_min = scale[0];
  a.scale_max = scale[1];
  a.gain = r.get<double>("gain", a.gain);
  a.gamma = r.get<double>("gamma", a.gamma);
  a.color = r.get<double>("color", a.color);
  a.noise = r.get<double>("noise", a.noise);
  a.blur = r.get<double>("blur", a.blur);
  a.asymmetric = r.get<bool>("asymmetric", a.asymmetric);
  a.vertical_shift = r.get<double>("vertical_shift", a.vertical_shift);
  a.occlusion = r.get<double>("occlusion", a.occlusion);
  a.blank_crops = r.get<double>("blank_crops", a.blank_crops);
  try {
    a.validate();
  } catch (const Error& e) {
    throw Error(r.source() + ": " + r.where("augment") + ": " + e.what());
  }
  return a;
}

HintTraining read_hints(const Reader& r) {
  r.only({"share", "tri_sgm_share", "min_confidence", "density", "noise", "outliers"});
  HintTraining h;
  h.share = r.get<double>("share", h.share);
  h.tri_sgm_share = r.get<double>("tri_sgm_share", h.tri_sgm_share);
  h.min_confidence = r.get<double>("min_confidence", h.min_confidence);
  const auto density = r.get<std::vector<double>>("density", {h.density_min, h.density_max});
  if (density.size() != 2) {
    throw Error(r.source() + ": " + r.where("density") + " must be [min, max]");
  }
  h.density_min = density[0];
  h.density_max = density[1];
  h.noise = r.get<double>("noise", h.noise);
  h.outliers = r.get<double>("outliers", h.outliers);
  try {
    h.validate();
  } catch (const Error& e) {
    throw Error(r.source() + ": " + r.path() + ": " + e.what());
  }
  return h;
}

// Training stages must not read a held-out set (validation, test sets).
void check_held_out(const TrainConfig& c) {
  std::vector<std::string> held = c.held_out;
  if (c.validate) {
    for (const std::string& n : c.validation.set_names()) held.push_back(n);
  }
  for (size_t i = 0; i < c.stages.size(); ++i) {
    for (const std::string& n : c.stages[i].dataset.set_names()) {
      if (std::find(held.begin(), held.end(), n) != held.end()) {
        throw Error(c.source + ": stages[" + std::to_string(i) + "] (" + c.stages[i].name +
                    ") trains on '" + n + "', a held-out (validation or test) set");
      }
    }
  }
}

}  // namespace

std::unique_ptr<Dataset> DatasetSpec::open() const {
  if (synthetic) return make_synthetic_dataset(synth, count);
  if (proxy) return make_proxy_labelled_dataset(make_dataset(files), proxy_labels);
  return make_dataset(files);
}

std::vector<std::string> DatasetSpec::set_names() const {
  std::vector<std::string> names;
  if (synthetic || files.kind.rfind("middlebury", 0) != 0) return names;
  std::vector<std::string> sets = files.sets;
  if (sets.empty() && !files.list.empty()) {
    for (const ListEntry& e : read_list_file(files.list, 1, 1, "set folder")) {
      sets.push_back(e.fields[0]);
    }
  }
  if (sets.empty()) {
    // Every folder directly under root: what the Middlebury readers read when no sets are named.
    namespace fs = std::filesystem;
    if (fs::is_directory(files.root)) {
      for (const auto& entry : fs::directory_iterator(files.root)) {
        if (entry.is_directory()) sets.push_back(entry.path().filename().string());
      }
    }
  }
  for (const std::string& s : sets) {
    names.push_back(std::filesystem::path(s).lexically_normal().filename().string());
  }
  return names;
}

TrainConfig parse_train_config(const std::string& text, const std::string& source,
                               const std::string& base) {
  const json j = parse_json_text(text, source);
  if (!j.is_object()) throw Error(source + ": the config must be a JSON object");
  TrainConfig c;
  c.source = source;
  const Reader r(j, "", c.source);
  r.only({"output", "variant", "maxdisp", "ratio", "seed", "rounds", "checkpoint_every",
          "log_every", "precision", "init", "init_partial", "stages", "validation", "held_out",
          "weight_average"});
  c.init = resolve(r.get<std::string>("init", ""), base);
  c.init_partial = r.get<bool>("init_partial", false);
  c.held_out = r.get<std::vector<std::string>>("held_out", {});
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
  if (r.has("precision")) {
    try {
      c.precision = parse_precision(r.get<std::string>("precision", "fp32"));
    } catch (const Error& e) {
      throw Error(source + ": " + e.what());
    }
  }
  c.weight_average = r.get<double>("weight_average", c.weight_average);
  if (c.weight_average != 0 && !(c.weight_average >= 0.5 && c.weight_average < 1)) {
    throw Error(source + ": weight_average must be 0 (off) or a decay in [0.5, 1), got " +
                std::to_string(c.weight_average));
  }
  if (c.rounds < 1) throw Error(source + ": rounds must be at least 1");
  if (c.checkpoint_every < 1) {
    throw Error(source +
                ": checkpoint_every must be at least 1 step (a checkpoint is also written "
                "at every stage's end and on Ctrl-C), got " +
                std::to_string(c.checkpoint_every));
  }
  if (r.has("log_every") && r.get<int64_t>("log_every", 1) < 1) {
    throw Error(source + ": log_every must be at least 1 step");
  }
  if (!j.contains("stages") || !j["stages"].is_array() || j["stages"].empty()) {
    throw Error(source + ": 'stages' must be a non-empty array");
  }
  for (size_t i = 0; i < j["stages"].size(); ++i) {
    const Reader s(j["stages"][i], "stages[" + std::to_string(i) + "]", c.source);
    s.only({"name", "kind", "dataset", "epochs", "lr", "milestones", "gamma", "crop", "batch",
            "max_steps_per_epoch", "augment", "pair_share", "hints", "loss"});
    StageConfig st;
    st.name = s.get<std::string>("name", "stage" + std::to_string(i));
    const std::string kind = s.get<std::string>("kind", "supervised");
    if (kind != "supervised" && kind != "self_supervised") {
      throw Error(source + ": " + s.where("kind") + " must be supervised or self_supervised");
    }
    st.supervised = kind == "supervised";
    st.dataset = read_dataset(s.child("dataset"), base, c.model.ratio);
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
    if (st.epochs < 1 || st.batch < 1) {
      throw Error(source + ": " + s.where("epochs/batch") + " must be at least 1");
    }
    // Adam's steps are about lr each: above 1 the weights leave any trained range in a step.
    if (!(st.lr > 0 && st.lr <= 1)) {
      throw Error(source + ": " + s.where("lr") + " must be in (0, 1], got " +
                  fmt::format("{:g}", st.lr));
    }
    if (s.has("augment")) st.augment = read_augment(s.child("augment"));
    st.pair_share = s.get<double>("pair_share", 0.0);
    if (!(st.pair_share >= 0 && st.pair_share <= 1)) {
      throw Error(source + ": " + s.where("pair_share") + " must be in [0, 1]");
    }
    if (s.has("hints")) st.hints = read_hints(s.child("hints"));
    if (st.hints.enabled() && !st.supervised) {
      throw Error(source + ": " + s.where("hints") +
                  ": guided steps sample the labels; a self-supervised stage has none");
    }
    st.loss = read_loss(s, st.supervised, c.model);
    c.stages.push_back(st);
  }
  if (j.contains("validation")) {
    const Reader v = r.child("validation");
    v.only({"dataset", "samples", "every", "batch_norm", "pair", "resize", "select", "hints",
            "unguided"});
    c.validate = true;
    c.validation = read_dataset(v.child("dataset"), base, c.model.ratio);
    if (c.validation.proxy) {
      throw Error(source + ": validation.dataset.proxy_labels: validation needs true ground truth");
    }
    c.validation_samples = v.get<int64_t>("samples", c.validation_samples);
    c.validation_every = v.get<int64_t>("every", 0);
    c.validation_pair = v.get<bool>("pair", false);
    try {
      c.validation_hints.source = parse_hint_source(v.get<std::string>("hints", "none"));
    } catch (const Error& e) {
      throw Error(source + ": " + v.where("hints") + ": " + e.what());
    }
    c.validation_unguided = v.get<bool>("unguided", false);
    if (c.validation_unguided && !c.validation_hints.enabled()) {
      throw Error(source + ": " + v.where("unguided") + " needs \"hints\": \"tri-sgm\"");
    }
    c.validation_select = read_validation_select(v, c.validation_pair);
    try {
      c.validation_batch_norm =
          parse_batch_norm_statistics(v.get<std::string>("batch_norm", "input"));
    } catch (const Error& e) {
      throw Error(source + ": validation.batch_norm: " + e.what());
    }
    if (c.validation_samples < 1 || c.validation_every < 0) {
      throw Error(source + ": validation.samples must be positive and validation.every >= 0");
    }
    c.validation_resize = v.get<std::vector<double>>("resize", {});
    for (double f : c.validation_resize) {
      if (!(f >= kMinRescale && f <= kMaxRescale) || f == 1) {
        throw Error(
            fmt::format("{}: {} lists factors in [{}, {}] other than 1 (the validation at "
                        "size 1 is always run)",
                        source, v.where("resize"), kMinRescale, kMaxRescale));
      }
    }
  }
  check_held_out(c);
  return c;
}

TrainConfig read_train_config(const std::string& path) {
  return parse_train_config(read_text_file(path, "a training config", size_t{1} << 20), path,
                            std::filesystem::path(path).parent_path().string());
}

}  // namespace tristereo
