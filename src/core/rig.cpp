#include "core/rig.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/file_util.h"
#include "core/image_limits.h"
#include "core/json_text.h"

namespace tristereo {

RigLayout parse_rig_layout(const std::string& name) {
  if (name == "inline") return RigLayout::kInline;
  if (name == "l-shaped") return RigLayout::kLShaped;
  throw Error("rig layout '" + name + "': expected inline or l-shaped");
}

const char* rig_layout_name(RigLayout layout) {
  return layout == RigLayout::kLShaped ? "l-shaped" : "inline";
}

void RigGeometry::validate(const std::string& origin) const {
  // Up to a focal length of a million pixels and a baseline of a kilometre: beyond, a typo
  // (or a unit that is not the one asked for) that would give depths of nonsense.
  auto positive = [&](double v, const char* name, double largest, const char* unit) {
    if (!(v > 0) || !std::isfinite(v) || v > largest) {
      throw Error(origin + ": rig field '" + name + "' must be a positive number up to " +
                  fmt::format("{:g} {}, got {:g}", largest, unit, v));
    }
  };
  positive(focal_px, "focal_px", 1e6, "px");
  positive(baseline_lr, "baseline_lr", 1e3, "m");
  if (layout == RigLayout::kLShaped) {
    // Top may stand nearer or farther than Right: any ratio.
    positive(baseline_lt, "baseline_lt", 1e3, "m");
  } else {
    positive(baseline_lm, "baseline_lm", 1e3, "m");
    if (baseline_lt != 0) {
      throw Error(origin +
                  ": rig field 'baseline_lt' (a Top camera's vertical baseline) belongs "
                  "to an L-shaped rig; give \"layout\": \"l-shaped\" or leave it out");
    }
  }
  if (layout == RigLayout::kInline && baseline_lr < baseline_lm) {
    throw Error(origin + ": baseline_lr (" + std::to_string(baseline_lr) +
                ") must be at least baseline_lm (" + std::to_string(baseline_lm) + ")");
  }
  if (width < 0 || height < 0) throw Error(origin + ": rig width/height must not be negative");
  if (!std::isfinite(cx) || !std::isfinite(cy)) {
    throw Error(origin + ": rig fields 'cx' and 'cy' must be finite numbers");
  }
  // A principal point outside the image is a typo (or another image size): points would be
  // placed off to the side of the camera.
  if (width > 0 && !(cx >= 0 && cx < width)) {
    throw Error(origin + ": rig field 'cx' (" + std::to_string(cx) + ") lies outside the image's " +
                std::to_string(width) + " columns");
  }
  if (height > 0 && !(cy >= 0 && cy < height)) {
    throw Error(origin + ": rig field 'cy' (" + std::to_string(cy) + ") lies outside the image's " +
                std::to_string(height) + " rows");
  }
}

void RigGeometry::check_image(int image_width, int image_height, const std::string& origin) const {
  if (width > 0 && height > 0 && (width != image_width || height != image_height)) {
    throw Error(origin + ": the rig is for " + std::to_string(width) + "x" +
                std::to_string(height) + " images, these are " + std::to_string(image_width) + "x" +
                std::to_string(image_height));
  }
  if (!(cx >= 0 && cx < image_width && cy >= 0 && cy < image_height)) {
    throw Error(origin + ": the rig's principal point (" + std::to_string(cx) + ", " +
                std::to_string(cy) + ") lies outside the " + std::to_string(image_width) + "x" +
                std::to_string(image_height) + " images");
  }
}

namespace {

// "views": [{"x": X} or {"y": Y}, ...], each the centre of a camera on one line through Left.
std::vector<RigView> parse_rig_views(const nlohmann::json& j, const std::string& path) {
  std::vector<RigView> views;
  if (!j.contains("views")) return views;
  if (!j["views"].is_array() || j["views"].empty()) {
    throw Error(path +
                ": rig field 'views' must be a non-empty array of {\"x\": m} or "
                "{\"y\": m} (each view's centre on the horizontal or vertical line through Left)");
  }
  for (size_t i = 0; i < j["views"].size(); ++i) {
    const nlohmann::json& v = j["views"][i];
    const std::string where = fmt::format("{}: rig field 'views[{}]'", path, i);
    if (!v.is_object() || v.size() != 1 || !(v.contains("x") || v.contains("y")) ||
        !v.begin()->is_number()) {
      throw Error(where +
                  " must be {\"x\": m} (a view on Left's row, x right) or {\"y\": m} (on "
                  "its column, y down: above is negative)");
    }
    const double at = v.begin()->get<double>();
    if (!std::isfinite(at) || std::abs(at) < 1e-4 || std::abs(at) > 1e3) {
      throw Error(where +
                  fmt::format(" lies {:g} m from Left; expected 0.1 mm to 1 km either way", at));
    }
    (v.contains("x") ? views.emplace_back().x : views.emplace_back().y) = at;
  }
  return views;
}

}  // namespace

RigGeometry read_rig(const std::string& path) {
  return parse_rig(read_text_file(path, "a rig description", size_t{1} << 20), path);
}

RigGeometry parse_rig(const std::string& text, const std::string& path) {
  const nlohmann::json j = parse_json_text(text, path);
  if (!j.is_object()) throw Error(path + ": a rig description is a JSON object");
  static const char* const kKeys[] = {"layout",      "focal_px",    "cx",          "cy",
                                      "baseline_lm", "baseline_lr", "baseline_lt", "width",
                                      "height",      "views"};
  for (const auto& [key, value] : j.items()) {
    if (std::find(std::begin(kKeys), std::end(kKeys), key) == std::end(kKeys)) {
      throw Error(path + ": unknown rig field '" + key +
                  "' (known: layout, focal_px, cx, cy, baseline_lm, baseline_lr, baseline_lt, "
                  "width, height, views)");
    }
  }
  RigGeometry rig;
  if (j.contains("layout")) {
    if (!j["layout"].is_string()) throw Error(path + ": rig field 'layout' is not a string");
    try {
      rig.layout = parse_rig_layout(j["layout"].get<std::string>());
    } catch (const Error& e) {
      throw Error(path + ": " + e.what());
    }
  }
  const bool l_shaped = rig.layout == RigLayout::kLShaped;
  if (l_shaped && j.contains("baseline_lm")) {
    throw Error(path +
                ": an L-shaped rig has no Middle camera: 'baseline_lm' belongs to an "
                "in-line rig (its Top camera's baseline is 'baseline_lt')");
  }
  auto number = [&](const char* key, double& out, bool required) {
    if (!j.contains(key)) {
      if (required) throw Error(path + ": rig description lacks '" + key + "'");
      return;
    }
    if (!j[key].is_number()) throw Error(path + ": rig field '" + key + "' is not a number");
    out = j[key].get<double>();
  };
  number("focal_px", rig.focal_px, true);
  rig.views = parse_rig_views(j, path);
  if (!l_shaped) number("baseline_lm", rig.baseline_lm, rig.views.empty());
  number("baseline_lr", rig.baseline_lr, true);
  // A rig of K views places each view itself: without a Middle, the ratio is 1 (unused).
  if (!rig.views.empty() && !j.contains("baseline_lm")) rig.baseline_lm = rig.baseline_lr;
  number("baseline_lt", rig.baseline_lt, l_shaped);
  double w = 0, h = 0;
  number("width", w, false);
  number("height", h, false);
  for (const auto& [name, v] : {std::pair<const char*, double>{"width", w}, {"height", h}}) {
    if (!(v >= 0 && v <= kMaxImageSide) || v != std::floor(v)) {
      throw Error(path + ": rig field '" + name + "' must be a whole number of pixels up to " +
                  std::to_string(kMaxImageSide) + ", got " + fmt::format("{:g}", v));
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
  const bool l_shaped = rig.layout == RigLayout::kLShaped;
  if (l_shaped) j["layout"] = rig_layout_name(rig.layout);
  j["focal_px"] = rig.focal_px;
  j["cx"] = rig.cx;
  j["cy"] = rig.cy;
  if (!l_shaped) j["baseline_lm"] = rig.baseline_lm;
  j["baseline_lr"] = rig.baseline_lr;
  if (l_shaped) j["baseline_lt"] = rig.baseline_lt;
  if (rig.width > 0) j["width"] = rig.width;
  if (rig.height > 0) j["height"] = rig.height;
  if (!rig.views.empty()) {
    j["views"] = nlohmann::ordered_json::array();
    for (const RigView& v : rig.views) {
      nlohmann::ordered_json one;
      one[v.y != 0 ? "y" : "x"] = v.y != 0 ? v.y : v.x;
      j["views"].push_back(one);
    }
  }
  return j.dump(2) + "\n";
}

void write_rig(const std::string& path, const RigGeometry& rig) {
  write_file_atomically(path, rig_json(rig));
}

}  // namespace tristereo
