#pragma once

#include <limits>
#include <vector>

#include "data/synthetic/scene.h"

namespace tristereo::synth {

struct Hit {
  double t = 0;  // ray parameter: origin + t * dir
  Vec3 point;    // world
  Vec3 local;    // texture coordinates (object frame for boxes)
  Vec3 normal;   // world, unit, facing the ray
  int material = -1;
  int object = -1;  // primitive index; -1 ground
};

// First-hit ray casting against a Scene: a bounding-volume hierarchy over the primitives and the
// ground plane apart.
class RayTracer {
 public:
  explicit RayTracer(const Scene& scene);

  // Nearest hit with t in (t_min, t_max); false for sky.
  bool trace(const Vec3& origin, const Vec3& dir, Hit& hit, double t_min = 1e-6,
             double t_max = std::numeric_limits<double>::infinity()) const;

  // The ground's material at a point of the plane (road, markings, pavement, grass), with the
  // marking edges filtered to `footprint`; returns the albedo.
  Vec3 ground_albedo(const Vec3& p, double footprint) const;

 private:
  struct Node {
    Vec3 lo, hi;
    int left = -1, right = -1;  // children; -1 for a leaf
    int first = 0, count = 0;   // leaf: range in order_
  };
  int build(int first, int count);
  bool intersect(int index, const Vec3& o, const Vec3& d, double t_min, double& t_best,
                 Hit& hit) const;

  const Scene& scene_;
  std::vector<Node> nodes_;
  std::vector<int> order_;
  std::vector<Vec3> box_lo_, box_hi_;
};

}  // namespace tristereo::synth
