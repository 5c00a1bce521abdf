#pragma once

#include <string>

namespace tristereo {

// A rectified trinocular rig: three pinhole cameras on one horizontal line, Left the reference,
// sharing focal length and principal point (pixels). Baselines in metres from Left.
struct RigGeometry {
  double focal_px = 0.0;
  double cx = 0.0, cy = 0.0;
  double baseline_lm = 0.193;  // Left - Middle
  double baseline_lr = 0.386;  // Left - Right (the paper's rig)
  int width = 0, height = 0;   // optional image size; 0 = not given

  double ratio() const { return baseline_lr / baseline_lm; }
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

// JSON: {"focal_px", "cx", "cy", "baseline_lm", "baseline_lr", optional "width", "height"}.
RigGeometry read_rig(const std::string& path);
// The same on a rig description's text; `path` names it in errors.
RigGeometry parse_rig(const std::string& text, const std::string& path);
// The rig description write_rig writes (width and height only when given).
std::string rig_json(const RigGeometry& rig);
void write_rig(const std::string& path, const RigGeometry& rig);

}  // namespace tristereo
