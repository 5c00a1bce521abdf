#include "core/rig.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.h"
#include "core/file_util.h"

namespace tristereo {

void RigGeometry::validate(const std::string& origin) const {
  auto positive = [&](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v)) {
      throw Error(origin + ": rig field '" + name + "' must be a positive number, got " +
                  std::to_string(v));
    }
  };
  positive(focal_px, "focal_px");
  positive(baseline_lm, "baseline_lm");
  positive(baseline_lr, "baseline_lr");
  if (baseline_lr < baseline_lm) {
    throw Error(origin + ": baseline_lr (" + std::to_string(baseline_lr) +
                ") must be at least baseline_lm (" + std::to_string(baseline_lm) + ")");
  }
  if (width < 0 || height < 0) throw Error(origin + ": rig width/height must not be negative");
}

RigGeometry read_rig(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open rig description");
  std::stringstream text;
  text << in.rdbuf();
  return parse_rig(text.str(), path);
}

RigGeometry parse_rig(const std::string& text, const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse errors, and numbers out of range
    throw Error(path + ": not valid JSON (" + e.what() + ")");
  }
  RigGeometry rig;
  auto number = [&](const char* key, double& out, bool required) {
    if (!j.contains(key)) {
      if (required) throw Error(path + ": rig description lacks '" + key + "'");
      return;
    }
    if (!j[key].is_number()) throw Error(path + ": rig field '" + key + "' is not a number");
    out = j[key].get<double>();
  };
  number("focal_px", rig.focal_px, true);
  number("baseline_lm", rig.baseline_lm, true);
  number("baseline_lr", rig.baseline_lr, true);
  double w = 0, h = 0;
  number("width", w, false);
  number("height", h, false);
  for (const auto& [name, v] : {std::pair<const char*, double>{"width", w}, {"height", h}}) {
    if (!(v >= 0 && v <= 1e6) || v != std::floor(v)) {
      throw Error(path + ": rig field '" + name + "' must be a whole number of pixels, got " +
                  std::to_string(v));
    }
  }
  rig.width = static_cast<int>(w);
  rig.height = static_cast<int>(h);
  rig.cx = w > 0 ? (w - 1) / 2 : 0;
  rig.cy = h > 0 ? (h - 1) / 2 : 0;
  number("cx", rig.cx, w <= 0);
  number("cy", rig.cy, h <= 0);
  rig.validate(path);
  return rig;
}

std::string rig_json(const RigGeometry& rig) {
  nlohmann::ordered_json j;
  j["focal_px"] = rig.focal_px;
  j["cx"] = rig.cx;
  j["cy"] = rig.cy;
  j["baseline_lm"] = rig.baseline_lm;
  j["baseline_lr"] = rig.baseline_lr;
  if (rig.width > 0) j["width"] = rig.width;
  if (rig.height > 0) j["height"] = rig.height;
  return j.dump(2) + "\n";
}

void write_rig(const std::string& path, const RigGeometry& rig) {
  write_file_atomically(path, rig_json(rig));
}

}  // namespace tristereo
