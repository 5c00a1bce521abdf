#include "eval/score_file.h"

#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/json_text.h"

namespace tristereo {

namespace {

using json = nlohmann::json;

json sums_json(const MetricSums& s) {
  return {s.pixels,       s.abs_error,     s.rel_error,     s.d1_outliers,
          s.px1_outliers, s.rel1_outliers, s.bad2_outliers, s.gross_outliers};
}

json breakdown_json(const MetricBreakdown& b) {
  return {sums_json(b.all), sums_json(b.ranges[0]), sums_json(b.ranges[1]), sums_json(b.ranges[2])};
}

json curve_json(const SparsificationCurve& c) {
  return {{"fractions", c.fractions},
          {"epe", c.epe},
          {"oracle", c.oracle},
          {"area", c.area},
          {"oracle_area", c.oracle_area}};
}

json levels_json(const std::vector<PooledSparsification::Level>& levels) {
  json out = json::array();
  for (const auto& l : levels) out.push_back({l.index, l.count, l.sum});
  return out;
}

json method_json(const MethodScore& m) {
  json samples = json::array();
  for (size_t i = 0; i < m.ids.size(); ++i) {
    json s = {{"id", m.ids[i]}, {"sums", breakdown_json(m.sample_sums.at(i))}};
    if (i < m.curves.size()) s["curve"] = curve_json(m.curves[i]);
    samples.push_back(std::move(s));
  }
  json pool = nullptr;
  if (m.pool) {
    pool = {{"confidence", levels_json(m.pool->confidence_levels())},
            {"error", levels_json(m.pool->error_levels())}};
  }
  return {{"name", m.name},
          {"has_confidence", m.has_confidence},
          {"sparse", m.sparse},
          {"gt_pixels", m.gt_pixels},
          {"seconds", m.seconds},
          {"samples", samples},
          {"pool", pool},
          {"flicker", {m.flicker.pixels, m.flicker.abs_change, m.flicker.over_1px}}};
}

// Reading: each field where it is expected, of its type, or an Error naming it.
struct Reader {
  const std::string& origin;

  const json& at(const json& j, const char* key, json::value_t type) const {
    if (!j.is_object() || !j.contains(key)) throw Error(origin + ": no \"" + key + "\"");
    const json& v = j.at(key);
    const bool number = type == json::value_t::number_float;
    if (number ? !v.is_number() : v.type() != type) {
      throw Error(origin + ": \"" + key + "\" is not of the expected type");
    }
    return v;
  }
  template <class T>
  T number(const json& j, const char* key) const {
    return at(j, key, json::value_t::number_float).get<T>();
  }
  MetricSums sums(const json& j) const {
    if (!j.is_array() || j.size() != 8 ||
        !std::all_of(j.begin(), j.end(), [](const json& v) { return v.is_number(); })) {
      throw Error(origin + ": a sample's sums are not 8 numbers");
    }
    return {j[0].get<int64_t>(), j[1].get<double>(),  j[2].get<double>(),  j[3].get<int64_t>(),
            j[4].get<int64_t>(), j[5].get<int64_t>(), j[6].get<int64_t>(), j[7].get<int64_t>()};
  }
  MetricBreakdown breakdown(const json& j) const {
    if (!j.is_array() || j.size() != 4) throw Error(origin + ": a sample's sums are not 4 rows");
    MetricBreakdown b;
    b.all = sums(j[0]);
    for (int r = 0; r < 3; ++r) b.ranges[r] = sums(j[r + 1]);
    return b;
  }
  SparsificationCurve curve(const json& j) const {
    SparsificationCurve c;
    c.fractions = at(j, "fractions", json::value_t::array).get<std::vector<double>>();
    c.epe = at(j, "epe", json::value_t::array).get<std::vector<double>>();
    c.oracle = at(j, "oracle", json::value_t::array).get<std::vector<double>>();
    c.area = number<double>(j, "area");
    c.oracle_area = number<double>(j, "oracle_area");
    return c;
  }
  std::vector<PooledSparsification::Level> levels(const json& j) const {
    std::vector<PooledSparsification::Level> out;
    for (const json& l : j) {
      if (!l.is_array() || l.size() != 3) throw Error(origin + ": a pool level is not 3 numbers");
      out.push_back({l[0].get<int64_t>(), l[1].get<int64_t>(), l[2].get<double>()});
    }
    return out;
  }
  MethodScore method(const json& j) const;
};

MethodScore Reader::method(const json& j) const {
  MethodScore m;
  m.name = at(j, "name", json::value_t::string).get<std::string>();
  m.has_confidence = at(j, "has_confidence", json::value_t::boolean).get<bool>();
  m.sparse = at(j, "sparse", json::value_t::boolean).get<bool>();
  m.gt_pixels = number<int64_t>(j, "gt_pixels");
  m.seconds = number<double>(j, "seconds");
  for (const json& s : at(j, "samples", json::value_t::array)) {
    m.ids.push_back(at(s, "id", json::value_t::string).get<std::string>());
    m.sample_sums.push_back(breakdown(at(s, "sums", json::value_t::array)));
    m.total.add(m.sample_sums.back());
    m.per_sample.push_back(finalize(m.sample_sums.back().all));
    if (s.contains("curve")) m.curves.push_back(curve(s.at("curve")));
  }
  const json& pool = j.contains("pool") ? j.at("pool") : json();
  if (!pool.is_null()) {
    m.pool = std::make_shared<PooledSparsification>(
        PooledSparsification::from_levels(levels(at(pool, "confidence", json::value_t::array)),
                                          levels(at(pool, "error", json::value_t::array))));
  }
  const json& f = at(j, "flicker", json::value_t::array);
  if (f.size() != 3) throw Error(origin + ": \"flicker\" is not 3 numbers");
  m.flicker = {f[0].get<int64_t>(), f[1].get<double>(), f[2].get<int64_t>()};
  return m;
}

}  // namespace

std::string scores_json(const ScoredRun& run) {
  json methods = json::array();
  for (const MethodScore& m : run.methods) methods.push_back(method_json(m));
  const json j = {
      {"scores_of", "tristereo eval"}, {"dataset", run.dataset},   {"shard", run.shard},
      {"shards", run.shards},          {"maxdisp", run.maxdisp},   {"resize", run.resize},
      {"pair_mode", run.pair_mode},    {"sequence", run.sequence}, {"methods", methods}};
  return j.dump() + "\n";
}

ScoredRun parse_scores(const std::string& text, const std::string& origin) {
  const json j = parse_json_text(text, origin);
  const Reader r{origin};
  if (r.at(j, "scores_of", json::value_t::string) != "tristereo eval") {
    throw Error(origin + ": not the scores of tristereo eval");
  }
  ScoredRun run;
  run.dataset = r.at(j, "dataset", json::value_t::string).get<std::string>();
  run.shard = r.number<int64_t>(j, "shard");
  run.shards = r.number<int64_t>(j, "shards");
  run.maxdisp = r.number<double>(j, "maxdisp");
  run.resize = r.number<double>(j, "resize");
  run.pair_mode = r.at(j, "pair_mode", json::value_t::boolean).get<bool>();
  run.sequence = r.at(j, "sequence", json::value_t::boolean).get<bool>();
  for (const json& m : r.at(j, "methods", json::value_t::array)) {
    run.methods.push_back(r.method(m));
  }
  if (run.shards < 1 || run.shard < 1 || run.shard > run.shards) {
    throw Error(fmt::format("{}: shard {} of {}", origin, run.shard, run.shards));
  }
  return run;
}

namespace {

// Where `b` was evaluated otherwise than `a`: what differs, or "".
std::string difference(const ScoredRun& a, const ScoredRun& b) {
  if (a.dataset != b.dataset) return "the dataset (" + a.dataset + ", " + b.dataset + ")";
  if (a.shards != b.shards) return fmt::format("the number of shards ({}, {})", a.shards, b.shards);
  if (a.maxdisp != b.maxdisp) return fmt::format("maxdisp ({}, {})", a.maxdisp, b.maxdisp);
  if (a.resize != b.resize || a.pair_mode != b.pair_mode) return "--resize or --pair-mode";
  if (a.methods.size() != b.methods.size()) return "the methods";
  for (size_t k = 0; k < a.methods.size(); ++k) {
    const MethodScore &x = a.methods[k], &y = b.methods[k];
    if (x.name != y.name || x.sparse != y.sparse || (x.pool == nullptr) != (y.pool == nullptr)) {
      return "the methods (" + x.name + ", " + y.name + ")";
    }
  }
  return "";
}

void append(MethodScore& into, const MethodScore& part) {
  for (size_t i = 0; i < part.ids.size(); ++i) {
    into.ids.push_back(part.ids[i]);
    into.sample_sums.push_back(part.sample_sums[i]);
    into.total.add(part.sample_sums[i]);
    into.per_sample.push_back(part.per_sample[i]);
  }
  into.curves.insert(into.curves.end(), part.curves.begin(), part.curves.end());
  if (into.pool) into.pool->add(*part.pool);
  into.gt_pixels += part.gt_pixels;
  into.seconds += part.seconds;
  into.flicker.add(part.flicker);
}

}  // namespace

ScoredRun merge_scored_runs(const std::vector<std::pair<std::string, ScoredRun>>& shards) {
  if (shards.empty()) throw Error("eval --merge: no scores to merge");
  const ScoredRun& first = shards.front().second;
  std::vector<const std::pair<std::string, ScoredRun>*> by_index(static_cast<size_t>(first.shards),
                                                                 nullptr);
  for (const auto& s : shards) {
    if (const std::string why = difference(first, s.second); !why.empty()) {
      throw Error(s.first + ": evaluated otherwise than " + shards.front().first + ": " + why);
    }
    auto& slot = by_index[static_cast<size_t>(s.second.shard - 1)];
    if (slot)
      throw Error(s.first + ": shard " + std::to_string(s.second.shard) + " again (" + slot->first +
                  " holds it)");
    slot = &s;
  }
  for (size_t k = 0; k < by_index.size(); ++k) {
    if (!by_index[k]) {
      throw Error(fmt::format("eval --merge: shard {}/{} is missing", k + 1, first.shards));
    }
  }
  if (first.sequence && first.shards > 1) {
    throw Error(
        "eval --merge: a sequence's flicker pairs consecutive frames, across the shards' "
        "boundaries too: evaluate a sequence in one process");
  }
  ScoredRun merged = first;
  merged.shard = merged.shards = 1;
  for (MethodScore& m : merged.methods) {
    MethodScore empty;
    empty.name = m.name;
    empty.has_confidence = m.has_confidence;
    empty.sparse = m.sparse;
    if (m.pool) empty.pool = std::make_shared<PooledSparsification>();
    m = std::move(empty);
  }
  for (const auto* s : by_index) {
    for (size_t k = 0; k < merged.methods.size(); ++k)
      append(merged.methods[k], s->second.methods[k]);
  }
  return merged;
}

}  // namespace tristereo
