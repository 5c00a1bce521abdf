#include "data/synthetic/scene.h"

#include <algorithm>
#include <cmath>

namespace tristereo::synth {

namespace {

class Builder {
 public:
  Builder(std::mt19937_64& rng, Scene& scene) : rng_(rng), scene_(scene) {}

  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  int integer(int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng_); }
  bool chance(double p) { return uniform(0, 1) < p; }

  Vec3 colour(double lo = 0.1, double hi = 0.9) {
    return {uniform(lo, hi), uniform(lo, hi), uniform(lo, hi)};
  }
  Vec3 tint(const Vec3& base, double spread) {
    auto c = [&](double v) { return std::clamp(v + uniform(-spread, spread), 0.02, 0.98); };
    return {c(base.x), c(base.y), c(base.z)};
  }

  int material(Pattern p, Vec3 a, Vec3 b, double scale) {
    Material m;
    m.pattern = p;
    m.colour_a = a;
    m.colour_b = b;
    m.scale = scale;
    m.seed = static_cast<uint32_t>(rng_());
    scene_.materials.push_back(m);
    return static_cast<int>(scene_.materials.size()) - 1;
  }

  // A random surface look: the mix teaches matching on texture and on its absence.
  int random_material(double scale_lo, double scale_hi) {
    const Vec3 a = colour();
    const Vec3 b = tint(a, 0.35);
    const double scale = uniform(scale_lo, scale_hi);
    switch (integer(0, 9)) {
      case 0:
        return material(Pattern::kFlat, a, a, scale);
      case 1:
      case 2:
        return material(Pattern::kStripes, a, b, scale);
      case 3:
        return material(Pattern::kBricks, a, tint(a, 0.25), scale);
      case 4:
        return material(Pattern::kChecker, a, b, scale);
      default:
        return material(Pattern::kNoise, a, b, scale);
    }
  }

  void box(Vec3 center, Vec3 half, double yaw, int mat) {
    Primitive p;
    p.shape = Primitive::Shape::kBox;
    p.center = center;
    p.half = half;
    p.yaw = yaw;
    p.material = mat;
    scene_.primitives.push_back(p);
  }
  void cylinder(double x, double z, double radius, double y_top, double y_bottom, int mat) {
    Primitive p;
    p.shape = Primitive::Shape::kCylinder;
    p.center = {x, 0.5 * (y_top + y_bottom), z};
    p.half = {radius, 0.5 * (y_bottom - y_top), 0};
    p.material = mat;
    scene_.primitives.push_back(p);
  }
  void sphere(Vec3 c, double r, int mat) {
    Primitive p;
    p.shape = Primitive::Shape::kSphere;
    p.center = c;
    p.radius = r;
    p.material = mat;
    scene_.primitives.push_back(p);
  }

 private:
  std::mt19937_64& rng_;
  Scene& scene_;
};

// Light from a random direction above, a random ambient share and sky.
void random_lighting(Builder& b, std::mt19937_64& rng, Scene& scene) {
  const double elevation = b.uniform(0.3, 1.1), azimuth = b.uniform(-2.5, 2.5);
  scene.light = Vec3{std::cos(elevation) * std::sin(azimuth), -std::sin(elevation),
                     std::cos(elevation) * std::cos(azimuth)}
                    .normalized();
  scene.ambient = b.uniform(0.25, 0.5);
  scene.sky_horizon = b.tint({0.78, 0.84, 0.9}, 0.08);
  scene.sky_zenith = b.tint({0.35, 0.55, 0.85}, 0.1);
  scene.sky_seed = static_cast<uint32_t>(rng());
}

// No ground plane: the tracer's ground lies beyond its horizon distance.
constexpr double kNoGround = 1e12;

// One random shape of size ~s at c: a box of any yaw, a sphere or an upright cylinder. (Every
// draw is its own statement: argument evaluation order is unspecified, list order is not.)
void random_shape(Builder& b, Vec3 c, double s, int mat) {
  const int shape = b.integer(0, 3);
  if (shape == 0) {
    b.sphere(c, s, mat);
  } else if (shape == 1) {
    const double radius = s * b.uniform(0.15, 0.6);
    const double top = c.y - s * b.uniform(0.5, 2.0);
    const double bottom = c.y + s * b.uniform(0.5, 2.0);
    b.cylinder(c.x, c.z, radius, top, bottom, mat);
  } else {
    const Vec3 half{s * b.uniform(0.2, 1.0), s * b.uniform(0.2, 1.0), s * b.uniform(0.2, 1.0)};
    const double yaw = b.uniform(-M_PI, M_PI);
    b.box(c, half, yaw, mat);
  }
}

Scene generate_objects(std::mt19937_64& rng, double fov) {
  Scene scene;
  Builder b(rng, scene);
  scene.ground.height = kNoGround;
  const double t = std::tan(fov / 2);
  // A background wall beyond every object, wider than the view, turned a little.
  const double wall_z = b.uniform(6.0, 60.0);
  const double wall_half = 3.0 * wall_z * t + 5.0;
  const double wall_x = b.uniform(-0.3, 0.3) * wall_z * t, wall_yaw = b.uniform(-0.6, 0.6);
  const int wall_mat = b.random_material(0.005 * wall_z, 0.08 * wall_z);
  b.box({wall_x, 0, wall_z + 2.0}, {wall_half, wall_half, 2.0}, wall_yaw, wall_mat);
  const int count = b.integer(8, 30);
  for (int i = 0; i < count; ++i) {
    // Log-uniform depth: as many near objects (large disparity) as far ones.
    const double z = std::exp(b.uniform(std::log(0.9), std::log(0.85 * wall_z)));
    const double s = z * t * b.uniform(0.03, 0.3);
    const Vec3 c{b.uniform(-1.1, 1.1) * z * t, b.uniform(-0.8, 0.8) * z * t, z};
    const int mat = b.random_material(0.01 * s, 0.2 * s);  // fine texture, as FlyingThings
    random_shape(b, c, s, mat);
  }
  random_lighting(b, rng, scene);
  return scene;
}

Scene generate_room(std::mt19937_64& rng, double fov) {
  Scene scene;
  Builder b(rng, scene);
  scene.ground.height = kNoGround;
  const double eye = b.uniform(0.8, 1.7);  // camera height: the floor is at y = eye
  const double height = b.uniform(2.4, 3.6), depth = b.uniform(3.0, 12.0);
  const double left = b.uniform(1.0, 4.0), right = b.uniform(1.0, 4.0), back = b.uniform(0.3, 1.0);
  const double th = 0.1, span = 2 * (depth + back + left + right);
  // Walls are plain more often than not, as painted walls are.
  auto wall_material = [&] {
    if (b.chance(0.5)) {
      const Vec3 c = b.colour(0.3, 0.95);
      return b.material(Pattern::kFlat, c, c, 1.0);
    }
    return b.random_material(0.05, 1.0);
  };
  const double mid_z = (depth - back) / 2, half_z = (depth + back) / 2 + th;
  const double wall_y = eye - height / 2, wall_half_y = height / 2 + th;
  const int floor = b.random_material(0.05, 0.8);
  b.box({0, eye + th, mid_z}, {span, th, half_z}, 0, floor);
  const int ceiling = wall_material();
  b.box({0, eye - height - th, mid_z}, {span, th, half_z}, 0, ceiling);
  const int left_wall = wall_material();
  b.box({-left - th, wall_y, mid_z}, {th, wall_half_y, half_z}, 0, left_wall);
  const int right_wall = wall_material();
  b.box({right + th, wall_y, mid_z}, {th, wall_half_y, half_z}, 0, right_wall);
  const int back_wall = wall_material();
  b.box({0, wall_y, depth + th}, {span, wall_half_y, th}, 0, back_wall);
  // Furniture on the floor and things on it; an occasional shape in the air, close by.
  const int furniture = b.integer(2, 10);
  for (int i = 0; i < furniture; ++i) {
    const double w = b.uniform(0.3, 1.2), h = b.uniform(0.3, 1.8), d = b.uniform(0.3, 1.0);
    const double z = b.uniform(1.0, depth - d), x = b.uniform(-left + w / 2, right - w / 2);
    const double yaw = b.chance(0.6) ? 0 : b.uniform(-0.8, 0.8);
    const int mat = b.random_material(0.02, 0.5);
    b.box({x, eye - h / 2, z}, {w / 2, h / 2, d / 2}, yaw, mat);
    if (b.chance(0.5)) {
      const double s = b.uniform(0.05, 0.2), dx = b.uniform(-w, w) / 3;
      const int on_top = b.random_material(0.01, 0.1);
      random_shape(b, {x + dx, eye - h - s, z}, s, on_top);
    }
  }
  const int near = b.integer(0, 3);
  for (int i = 0; i < near; ++i) {
    const double z = b.uniform(0.8, 2.5), s = b.uniform(0.05, 0.25);
    const Vec3 c{b.uniform(-0.8, 0.8) * z * std::tan(fov / 2), b.uniform(-0.5, 0.8), z};
    const int mat = b.random_material(0.01, 0.2);
    random_shape(b, c, s, mat);
  }
  random_lighting(b, rng, scene);
  return scene;
}

// Horizontal structure in front of a wall: shelving (long thin boards, plain or banded),
// railings, banded boxes and blinds, the wall itself often banded. Matched along rows, most of it
// is ambiguous; along columns it is not.
Scene generate_shelves(std::mt19937_64& rng, double fov) {
  Scene scene;
  Builder b(rng, scene);
  scene.ground.height = kNoGround;
  const double t = std::tan(fov / 2);
  const auto bands = [&](double lo, double hi) {
    const Vec3 a = b.colour(0.2, 0.9);
    const Vec3 c = b.tint(a, 0.4);
    const double scale = b.uniform(lo, hi);
    return b.material(Pattern::kBands, a, c, scale);
  };
  const auto plain = [&] {
    const Vec3 c = b.colour(0.2, 0.9);
    return b.material(Pattern::kFlat, c, c, 1.0);
  };
  const double wall_z = b.uniform(3.0, 15.0), wall_half = 3.0 * wall_z * t + 5.0;
  const int wall = b.chance(0.6) ? bands(0.02 * wall_z, 0.08 * wall_z) : plain();
  b.box({0, 0, wall_z + 0.5}, {wall_half, wall_half, 0.5}, b.uniform(-0.3, 0.3), wall);
  const int boards = b.integer(4, 12);
  for (int i = 0; i < boards; ++i) {
    const double z = std::exp(b.uniform(std::log(1.0), std::log(0.9 * wall_z)));
    const double half_x = b.uniform(0.3, 1.2) * z * t, half_y = b.uniform(0.004, 0.02) * z;
    const Vec3 c{b.uniform(-0.8, 0.8) * z * t, b.uniform(-0.7, 0.7) * z * t, z};
    const int mat = b.chance(0.5) ? plain() : bands(0.2 * half_y, 0.8 * half_y);
    b.box(c, {half_x, half_y, b.uniform(0.1, 0.3)}, 0, mat);
  }
  const int rails = b.integer(1, 4);
  for (int i = 0; i < rails; ++i) {
    const double z = b.uniform(0.8, 0.5 * wall_z), half_y = b.uniform(0.01, 0.03);
    const Vec3 c{b.uniform(-0.3, 0.3) * z * t, b.uniform(-0.5, 0.7) * z * t, z};
    const int mat = plain();
    b.box(c, {b.uniform(0.8, 2.0) * z * t, half_y, half_y}, b.uniform(-0.2, 0.2), mat);
  }
  const int blocks = b.integer(2, 8);
  for (int i = 0; i < blocks; ++i) {
    const double z = b.uniform(1.0, 0.9 * wall_z), s = z * t * b.uniform(0.05, 0.25);
    const Vec3 c{b.uniform(-0.9, 0.9) * z * t, b.uniform(-0.7, 0.7) * z * t, z};
    const int mat = bands(0.05 * s, 0.3 * s);
    b.box(c, {s * b.uniform(0.5, 1.5), s * b.uniform(0.5, 1.5), s * b.uniform(0.3, 1.0)},
          b.uniform(-0.6, 0.6), mat);
  }
  random_lighting(b, rng, scene);
  return scene;
}

// The road, its markings, pavements and verges (drawn by the ray tracer, not as boxes).
void street_ground(Builder& b, GroundLayout& g) {
  g.height = b.uniform(1.3, 1.8);
  g.road_half = b.uniform(3.2, 5.5);
  g.road_center = b.uniform(-0.4, 0.4) * g.road_half;
  g.pavement = b.uniform(2.0, 4.0);
  g.dash_length = b.uniform(2.0, 4.0);
  g.dash_gap = b.uniform(3.0, 8.0);
  const double grey = b.uniform(0.18, 0.4);
  g.asphalt = b.material(Pattern::kNoise, {grey, grey, grey * 1.03},
                         {grey * 0.7, grey * 0.7, grey * 0.72}, b.uniform(0.05, 0.4));
  g.marking = b.material(Pattern::kNoise, {0.9, 0.9, 0.88}, {0.75, 0.75, 0.72}, 0.1);
  // One draw per statement (the order of draws inside an argument list is the compiler's), in
  // the order GCC used before, so that the same seed renders the same scenes as it did.
  {
    const double scale = b.uniform(0.2, 0.5);
    const Vec3 mortar = b.tint({0.45, 0.42, 0.4}, 0.1), brick = b.tint({0.55, 0.5, 0.45}, 0.15);
    g.paving = b.material(Pattern::kBricks, brick, mortar, scale);
  }
  {
    const double scale = b.uniform(0.1, 0.6);
    const Vec3 dark = b.tint({0.15, 0.3, 0.1}, 0.08), light = b.tint({0.25, 0.45, 0.15}, 0.1);
    g.grass = b.material(Pattern::kNoise, light, dark, scale);
  }
}

// Where a street's objects stand: the ground's height (y grows downwards) and the kerbs' x.
struct StreetFrame {
  double y0;
  double kerb_x[2];
};

void street_kerbs(Builder& b, const StreetFrame& f) {
  const int kerb_mat = b.material(Pattern::kNoise, {0.6, 0.6, 0.58}, {0.45, 0.45, 0.44}, 0.15);
  const double kerb_h = b.uniform(0.1, 0.18);
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? -1 : 1;
    b.box({f.kerb_x[side] + sign * 0.15, f.y0 - kerb_h / 2, 150.0}, {0.15, kerb_h / 2, 150.0}, 0,
          kerb_mat);
  }
}

// Buildings along both sides, from near to far, then a far backdrop.
void street_buildings(Builder& b, const GroundLayout& g, const StreetFrame& f, double fov) {
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? -1 : 1;
    double z = b.uniform(-2.0, 8.0);
    while (z < 220.0) {
      const double length = b.uniform(6.0, 30.0);
      if (b.chance(0.85)) {
        const double setback = b.uniform(0.0, 4.0);
        const double depth = b.uniform(6.0, 16.0);
        const double height = b.uniform(4.0, 35.0);
        const double x_face = f.kerb_x[side] + sign * (0.3 + g.pavement + setback);
        const Vec3 wall = b.colour(0.25, 0.85);
        int mat = 0;
        if (b.chance(0.6)) {
          const double scale = b.uniform(1.5, 3.5);
          const Vec3 frames = b.tint(wall, 0.1);
          mat = b.material(Pattern::kWindows, wall, frames, scale);
        } else {
          mat = b.random_material(0.2, 2.0);
        }
        b.box({x_face + sign * depth / 2, f.y0 - height / 2, z + length / 2},
              {depth / 2, height / 2, length / 2}, 0, mat);
      }
      z += length + b.uniform(0.0, 6.0);
    }
  }
  const int backdrop_count = b.integer(3, 7);
  for (int i = 0; i < backdrop_count; ++i) {
    const double z = b.uniform(250.0, 450.0);
    const double x = b.uniform(-0.6, 0.6) * z * std::tan(fov / 2);
    const double w = b.uniform(20.0, 80.0), h = b.uniform(15.0, 60.0);
    const int mat = b.random_material(1, 6);
    const double half_depth = b.uniform(5.0, 20.0);
    b.box({x, f.y0 - h / 2, z}, {w / 2, h / 2, half_depth}, 0, mat);
  }
}

// Vehicles on the road: body, cabin and a dark underbody, turned a little.
void street_vehicles(Builder& b, const GroundLayout& g, const StreetFrame& f) {
  const int vehicles = b.integer(2, 8);
  for (int i = 0; i < vehicles; ++i) {
    const double z = b.uniform(4.0, 90.0);
    const double x = g.road_center + b.uniform(-0.7, 0.7) * g.road_half;
    const double yaw = b.uniform(-0.35, 0.35);
    const double len = b.uniform(3.6, 5.0), wid = b.uniform(1.6, 2.0);
    const double body_h = b.uniform(0.6, 0.9), cabin_h = b.uniform(0.4, 0.7);
    const Vec3 paint = b.colour(0.05, 0.95);
    const int body = b.chance(0.5) ? b.material(Pattern::kFlat, paint, paint, 1.0)
                                   : b.material(Pattern::kNoise, paint, b.tint(paint, 0.08), 0.3);
    const int glass = b.material(Pattern::kNoise, {0.15, 0.18, 0.22}, {0.3, 0.35, 0.4}, 0.2);
    const int tyre = b.material(Pattern::kFlat, {0.06, 0.06, 0.06}, {0.06, 0.06, 0.06}, 1.0);
    b.box({x, f.y0 - 0.2, z}, {wid / 2 - 0.1, 0.2, len / 2 - 0.3}, yaw, tyre);
    b.box({x, f.y0 - 0.4 - body_h / 2, z}, {wid / 2, body_h / 2, len / 2}, yaw, body);
    b.box({x, f.y0 - 0.4 - body_h - cabin_h / 2, z - 0.1}, {wid / 2 - 0.15, cabin_h / 2, len / 4},
          yaw, glass);
  }
}

// Poles (thin) on the pavements, some carrying signs.
void street_poles(Builder& b, const StreetFrame& f) {
  const int poles = b.integer(3, 10);
  const int pole_mat = b.material(Pattern::kNoise, {0.5, 0.5, 0.52}, {0.35, 0.35, 0.36}, 0.2);
  for (int i = 0; i < poles; ++i) {
    const int side = b.integer(0, 1);
    const double sign = side == 0 ? -1 : 1;
    const double x = f.kerb_x[side] + sign * b.uniform(0.4, 1.0);
    const double z = b.uniform(3.0, 80.0);
    const double r = b.uniform(0.03, 0.12), h = b.uniform(2.5, 7.0);
    b.cylinder(x, z, r, f.y0 - h, f.y0, pole_mat);
    if (b.chance(0.6)) {
      const double s = b.uniform(0.25, 0.45);
      const Vec3 sign_colour = b.chance(0.5) ? Vec3{0.8, 0.1, 0.1} : Vec3{0.1, 0.25, 0.75};
      const int mat = b.chance(0.5)
                          ? b.material(Pattern::kStripes, sign_colour, {0.95, 0.95, 0.95}, s / 2)
                          : b.material(Pattern::kFlat, sign_colour, sign_colour, 1.0);
      b.box({x, f.y0 - h + s, z - r - 0.03}, {s, s, 0.02}, b.uniform(-0.3, 0.3), mat);
    }
  }
}

void street_trees(Builder& b, const GroundLayout& g, const StreetFrame& f) {
  const int trees = b.integer(0, 8);
  const int bark = b.material(Pattern::kStripes, {0.35, 0.25, 0.15}, {0.25, 0.17, 0.1}, 0.08);
  for (int i = 0; i < trees; ++i) {
    const int side = b.integer(0, 1);
    const double sign = side == 0 ? -1 : 1;
    const double x = f.kerb_x[side] + sign * b.uniform(0.8, g.pavement);
    const double z = b.uniform(4.0, 100.0);
    const double trunk = b.uniform(1.8, 3.5), crown = b.uniform(1.0, 2.5);
    b.cylinder(x, z, b.uniform(0.12, 0.3), f.y0 - trunk, f.y0, bark);
    const double scale = b.uniform(0.1, 0.4);
    const Vec3 dark = b.tint({0.08, 0.25, 0.06}, 0.05), light = b.tint({0.2, 0.45, 0.15}, 0.1);
    const int leaves = b.material(Pattern::kNoise, light, dark, scale);
    b.sphere({x, f.y0 - trunk - crown * 0.8, z}, crown, leaves);
  }
}

void street_clutter(Builder& b, const GroundLayout& g, const StreetFrame& f) {
  const int clutter = b.integer(2, 8);
  for (int i = 0; i < clutter; ++i) {
    const int side = b.integer(0, 1);
    const double sign = side == 0 ? -1 : 1;
    const double x = f.kerb_x[side] + sign * b.uniform(0.4, g.pavement);
    const double s = b.uniform(0.2, 0.8);
    // One draw per statement (the order of draws inside an argument list is the compiler's);
    // the order is the one GCC used before, so that the same seed renders the same scenes.
    const int mat = b.random_material(0.05, 0.5);
    const double yaw = b.uniform(-1, 1);
    const double sx = s * b.uniform(0.5, 1.5);
    const double z = b.uniform(2.0, 60.0);
    b.box({x, f.y0 - s, z}, {sx, s, s}, yaw, mat);
  }
}

// Something close in most scenes, so that disparities reach the top of the range.
void street_near(Builder& b, const StreetFrame& f, double fov) {
  const int near = b.integer(0, 2);
  for (int i = 0; i < near; ++i) {
    const double z = b.uniform(1.0, 4.0);
    const double x = b.uniform(-0.8, 0.8) * z * std::tan(fov / 2);
    if (b.chance(0.5)) {
      const double s = b.uniform(0.1, 0.3);
      const int mat = b.random_material(0.02, 0.2);
      const double yaw = b.uniform(-1, 1);
      const double hy = b.uniform(0.2, 1.2);
      const double lift = b.uniform(0.3, 1.2);
      b.box({x, f.y0 - lift, z + s}, {s, hy, s}, yaw, mat);
    } else {
      const int mat = b.random_material(0.02, 0.2);
      const double top = b.uniform(1.5, 4.0);
      const double radius = b.uniform(0.03, 0.1);
      b.cylinder(x, z, radius, f.y0 - top, f.y0, mat);
    }
  }
}

// A street in the order of its draws (the same seed renders the same scene).
Scene generate_street(std::mt19937_64& rng, double fov) {
  Scene scene;
  Builder b(rng, scene);
  GroundLayout& g = scene.ground;
  street_ground(b, g);
  const StreetFrame f{g.height, {g.road_center - g.road_half, g.road_center + g.road_half}};
  street_kerbs(b, f);
  street_buildings(b, g, f, fov);
  street_vehicles(b, g, f);
  street_poles(b, f);
  street_trees(b, g, f);
  street_clutter(b, g, f);
  street_near(b, f, fov);
  random_lighting(b, rng, scene);
  return scene;
}

}  // namespace

Scene generate_scene(std::mt19937_64& rng, double fov, SceneFamily family) {
  switch (family) {
    case SceneFamily::kObjects:
      return generate_objects(rng, fov);
    case SceneFamily::kRoom:
      return generate_room(rng, fov);
    case SceneFamily::kShelves:
      return generate_shelves(rng, fov);
    default:
      return generate_street(rng, fov);
  }
}

}  // namespace tristereo::synth
