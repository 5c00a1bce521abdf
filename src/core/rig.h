#pragma once

#include <string>
#include <vector>

namespace tristereo {

// How the three cameras stand: on one horizontal line (Left, Middle, Right), or L-shaped (the
// paper's alternative: Top above Left, Right to its right).
enum class RigLayout { kInline, kLShaped };
// "inline" | "l-shaped"; throws Error naming the value otherwise.
RigLayout parse_rig_layout(const std::string& name);
const char* rig_layout_name(RigLayout layout);

// A rectified trinocular rig: three pinhole cameras sharing focal length and principal point
// (pixels), Left the reference; in line (Middle and Right on Left's row) or L-shaped (Right on
// Left's row, Top on Left's column above it). Baselines in metres from Left. The disparity is
// Left's, in pixels of the L-R baseline, whatever the layout.
// A matched view of a rig of any number of cameras: its camera's centre in Left's rectified frame
// (m; x right, y down), on the horizontal (y = 0) or the vertical (x = 0) line through Left.
struct RigView {
  double x = 0, y = 0;
};

struct RigGeometry {
  RigLayout layout = RigLayout::kInline;
  double focal_px = 0.0;
  double cx = 0.0, cy = 0.0;
  double baseline_lm = 0.193;  // Left - Middle (in line)
  double baseline_lr = 0.386;  // Left - Right (the paper's rig)
  double baseline_lt = 0.0;    // Left - Top (L-shaped)
  int width = 0, height = 0;   // optional image size; 0 = not given
  // A rig of K views (rig.json "views": [{"x": 0.16}, {"y": -0.08}, ...]): the views matched
  // beside Left, in the order their images are given (infer --views); the disparity stays in
  // pixels of baseline_lr. Empty: the layout's Middle (Top) and Right.
  std::vector<RigView> views;

  // b_LR over the second pair's baseline (b_LM in line, b_LT L-shaped): the second pair's
  // disparity is d / ratio. In line ratio >= 1; L-shaped any ratio > 0.
  double ratio() const {
    return baseline_lr / (layout == RigLayout::kLShaped ? baseline_lt : baseline_lm);
  }
  // Depth (m) of a wide-scale disparity (px); 0 for d <= 0.
  double depth(double disparity_lr) const {
    return disparity_lr > 0 ? focal_px * baseline_lr / disparity_lr : 0.0;
  }
  // The point (m) seen at pixel (x, y) with wide-scale disparity d, in the Left camera's frame
  // (x right, y down, z forward); z is 0 for d <= 0.
  struct Point {
    double x, y, z;
  };
  Point point(double x, double y, double disparity_lr) const {
    const double z = depth(disparity_lr);
    return {(x - cx) * z / focal_px, (y - cy) * z / focal_px, z};
  }
  // Throws Error naming the bad field and `origin`.
  void validate(const std::string& origin) const;
  // Throws Error where the rig does not describe images of this size: another width and height
  // than its own (where it gives them), or a principal point outside them.
  void check_image(int image_width, int image_height, const std::string& origin) const;
};

// JSON: {"focal_px", "cx", "cy", "baseline_lm", "baseline_lr", optional "width", "height"}; an
// L-shaped rig {"layout": "l-shaped", "focal_px", "cx", "cy", "baseline_lt", "baseline_lr", ...}.
RigGeometry read_rig(const std::string& path);
// The same on a rig description's text; `path` names it in errors.
RigGeometry parse_rig(const std::string& text, const std::string& path);
// The rig description write_rig writes (width and height only when given).
std::string rig_json(const RigGeometry& rig);
void write_rig(const std::string& path, const RigGeometry& rig);

}  // namespace tristereo
