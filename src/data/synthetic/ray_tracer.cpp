#include "data/synthetic/ray_tracer.h"

#include <algorithm>
#include <cmath>

#include "data/synthetic/texture.h"

namespace tristereo::synth {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kGroundFar = 3000.0;  // beyond this the ground counts as horizon (sky)

bool ray_box(const Vec3& lo, const Vec3& hi, const Vec3& o, const Vec3& inv, double t_max) {
  double t0 = 0, t1 = t_max;
  for (int a = 0; a < 3; ++a) {
    double ta = (lo[a] - o[a]) * inv[a], tb = (hi[a] - o[a]) * inv[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

Vec3 rotate_y(const Vec3& v, double c, double s) {
  return {c * v.x + s * v.z, v.y, -s * v.x + c * v.z};
}

// Coverage of [a, b] by a pixel of width `fp` centred at x.
double band(double x, double a, double b, double fp) {
  fp = std::max(fp, 1e-6);
  const double lo = std::max(a, x - fp / 2), hi = std::min(b, x + fp / 2);
  return std::clamp((hi - lo) / fp, 0.0, 1.0);
}

}  // namespace

RayTracer::RayTracer(const Scene& scene) : scene_(scene) {
  const size_t n = scene.primitives.size();
  box_lo_.resize(n);
  box_hi_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const Primitive& p = scene.primitives[i];
    Vec3 e;
    if (p.shape == Primitive::Shape::kBox) {
      const double c = std::abs(std::cos(p.yaw)), s = std::abs(std::sin(p.yaw));
      e = {c * p.half.x + s * p.half.z, p.half.y, s * p.half.x + c * p.half.z};
    } else if (p.shape == Primitive::Shape::kCylinder) {
      e = {p.half.x, p.half.y, p.half.x};
    } else {
      e = {p.radius, p.radius, p.radius};
    }
    box_lo_[i] = p.center - e;
    box_hi_[i] = p.center + e;
    order_.push_back(static_cast<int>(i));
  }
  if (n > 0) build(0, static_cast<int>(n));
}

int RayTracer::build(int first, int count) {
  Node node;
  node.lo = {kInf, kInf, kInf};
  node.hi = {-kInf, -kInf, -kInf};
  for (int k = first; k < first + count; ++k) {
    const int i = order_[k];
    node.lo = {std::min(node.lo.x, box_lo_[i].x), std::min(node.lo.y, box_lo_[i].y),
               std::min(node.lo.z, box_lo_[i].z)};
    node.hi = {std::max(node.hi.x, box_hi_[i].x), std::max(node.hi.y, box_hi_[i].y),
               std::max(node.hi.z, box_hi_[i].z)};
  }
  const int index = static_cast<int>(nodes_.size());
  nodes_.push_back(node);
  if (count <= 2) {
    nodes_[index].first = first;
    nodes_[index].count = count;
    return index;
  }
  // Median split of the centres along the widest axis.
  const Vec3 extent = node.hi - node.lo;
  const int axis =
      extent.x >= extent.y && extent.x >= extent.z ? 0 : (extent.y >= extent.z ? 1 : 2);
  auto centre = [&](int i) { return 0.5 * (box_lo_[i][axis] + box_hi_[i][axis]); };
  std::nth_element(order_.begin() + first, order_.begin() + first + count / 2,
                   order_.begin() + first + count,
                   [&](int a, int b) { return centre(a) < centre(b); });
  const int left = build(first, count / 2);
  const int right = build(first + count / 2, count - count / 2);
  nodes_[index].left = left;
  nodes_[index].right = right;
  return index;
}

bool RayTracer::intersect(int index, const Vec3& o, const Vec3& d, double t_min, double& t_best,
                          Hit& hit) const {
  const Primitive& p = scene_.primitives[index];
  bool found = false;
  switch (p.shape) {
    case Primitive::Shape::kBox: {
      const double c = std::cos(p.yaw), s = std::sin(p.yaw);
      // Into the box frame: rotate by -yaw.
      const Vec3 lo = rotate_y(o - p.center, c, -s), ld = rotate_y(d, c, -s);
      double t0 = -kInf, t1 = kInf;
      int axis0 = 0;
      double sign0 = 1;
      for (int a = 0; a < 3; ++a) {
        const double h = p.half[a];
        if (std::abs(ld[a]) < 1e-12) {
          if (lo[a] < -h || lo[a] > h) return false;
          continue;
        }
        double ta = (-h - lo[a]) / ld[a], tb = (h - lo[a]) / ld[a];
        double sa = -1;
        if (ta > tb) {
          std::swap(ta, tb);
          sa = 1;
        }
        if (ta > t0) {
          t0 = ta;
          axis0 = a;
          sign0 = sa;
        }
        t1 = std::min(t1, tb);
      }
      if (t0 > t1 || t0 <= t_min || t0 >= t_best) return false;  // camera inside a box: miss
      Vec3 ln{0, 0, 0};
      (axis0 == 0 ? ln.x : axis0 == 1 ? ln.y : ln.z) = sign0;
      t_best = t0;
      hit.t = t0;
      hit.local = lo + ld * t0;
      hit.normal = rotate_y(ln, c, s);
      found = true;
      break;
    }
    case Primitive::Shape::kCylinder: {
      const double ex = o.x - p.center.x, ez = o.z - p.center.z, r = p.half.x;
      const double a = d.x * d.x + d.z * d.z, b = 2 * (d.x * ex + d.z * ez),
                   cc = ex * ex + ez * ez - r * r;
      const double y_top = p.center.y - p.half.y, y_bottom = p.center.y + p.half.y;
      if (a > 1e-12) {
        const double disc = b * b - 4 * a * cc;
        if (disc >= 0) {
          const double t = (-b - std::sqrt(disc)) / (2 * a);
          const double y = o.y + t * d.y;
          if (t > t_min && t < t_best && y >= y_top && y <= y_bottom) {
            t_best = t;
            hit.t = t;
            hit.normal = Vec3{ex + t * d.x, 0, ez + t * d.z} * (1.0 / r);
            hit.local = o + d * t - Vec3{p.center.x, 0, p.center.z};
            found = true;
          }
        }
      }
      if (std::abs(d.y) > 1e-12) {  // the top cap
        const double t = (y_top - o.y) / d.y;
        const double qx = ex + t * d.x, qz = ez + t * d.z;
        if (t > t_min && t < t_best && qx * qx + qz * qz <= r * r) {
          t_best = t;
          hit.t = t;
          hit.normal = {0, -1, 0};
          hit.local = o + d * t;
          found = true;
        }
      }
      break;
    }
    case Primitive::Shape::kSphere: {
      const Vec3 e = o - p.center;
      const double a = d.dot(d), b = 2 * d.dot(e), cc = e.dot(e) - p.radius * p.radius;
      const double disc = b * b - 4 * a * cc;
      if (disc < 0) return false;
      const double t = (-b - std::sqrt(disc)) / (2 * a);
      if (t <= t_min || t >= t_best) return false;
      t_best = t;
      hit.t = t;
      hit.normal = (e + d * t) * (1.0 / p.radius);
      hit.local = o + d * t;
      found = true;
      break;
    }
  }
  if (found) {
    hit.material = p.material;
    hit.object = index;
  }
  return found;
}

bool RayTracer::trace(const Vec3& o, const Vec3& d, Hit& hit, double t_min, double t_max) const {
  double t_best = t_max;
  bool found = false;
  // The ground plane y = height (y points down).
  if (d.y > 1e-12) {
    const double t = (scene_.ground.height - o.y) / d.y;
    const double z = o.z + t * d.z;
    if (t > t_min && t < t_best && z < kGroundFar) {
      t_best = t;
      hit.t = t;
      hit.normal = {0, -1, 0};
      hit.local = o + d * t;
      hit.material = -1;
      hit.object = -1;
      found = true;
    }
  }
  if (!nodes_.empty()) {
    const Vec3 inv{1.0 / d.x, 1.0 / d.y, 1.0 / d.z};
    int stack[64];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& n = nodes_[stack[--top]];
      if (!ray_box(n.lo, n.hi, o, inv, t_best)) continue;
      if (n.left < 0) {
        for (int k = n.first; k < n.first + n.count; ++k) {
          found |= intersect(order_[k], o, d, t_min, t_best, hit);
        }
      } else {
        stack[top++] = n.left;
        stack[top++] = n.right;
      }
    }
  }
  if (found) {
    hit.point = o + d * hit.t;
    if (hit.normal.dot(d) > 0) hit.normal = hit.normal * -1.0;
  }
  return found;
}

Vec3 RayTracer::ground_albedo(const Vec3& p, double fp) const {
  const GroundLayout& g = scene_.ground;
  const auto& mats = scene_.materials;
  const double x = p.x - g.road_center, ax = std::abs(x);
  const Vec3 n{0, -1, 0};
  const Vec3 asphalt = albedo(mats[g.asphalt], p, n, fp);
  const Vec3 paving = albedo(mats[g.paving], p, n, fp);
  const Vec3 grass = albedo(mats[g.grass], p, n, fp);
  const double kerb_out = g.road_half + 0.3, pave_out = kerb_out + g.pavement;
  const double on_road = band(ax, 0, g.road_half, fp);
  const double on_pavement = band(ax, g.road_half, pave_out, fp);
  Vec3 base = asphalt * on_road + paving * on_pavement + grass * (1 - on_road - on_pavement);
  // Markings: a dashed centre line and solid edge lines.
  const double period = g.dash_length + g.dash_gap;
  const double phase = p.z - period * std::floor(p.z / period);
  const double dash = band(phase, 0, g.dash_length, fp) * band(x, -0.075, 0.075, fp);
  const double edge = band(ax, g.road_half - 0.45, g.road_half - 0.3, fp);
  const double mark = std::clamp(dash + edge, 0.0, 1.0);
  const Vec3 paint = albedo(mats[g.marking], p, n, fp);
  return base * (1 - mark) + paint * mark;
}

}  // namespace tristereo::synth
