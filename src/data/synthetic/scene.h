#pragma once

// Procedural driving scenes for the synthetic trinocular generator: a ground plane with road,
// markings and pavements, kerbs, buildings, vehicles, poles and signs, trees, clutter, a far
// backdrop and sky. Camera frame of the Left camera: x right, y down, z forward (metres).

#include <cstdint>
#include <random>
#include <vector>

#include "data/synthetic/vec3.h"

namespace tristereo::synth {

enum class Pattern {
  kFlat,     // one colour (texture-poor)
  kNoise,    // fractal value noise between two colours
  kStripes,  // stripes along one local axis
  kBricks,   // brick/paving courses with mortar
  kWindows,  // facade: wall noise with a grid of dark windows
  kChecker,
  kBands,  // horizontal bands (blinds, courses, shelving): a function of the world's height
};

struct Material {
  Pattern pattern = Pattern::kNoise;
  Vec3 colour_a{0.5, 0.5, 0.5}, colour_b{0.4, 0.4, 0.4};
  double scale = 1.0;  // feature size in metres
  uint32_t seed = 0;
};

// A box turned by `yaw` about the vertical axis, a vertical cylinder, or a sphere.
struct Primitive {
  enum class Shape { kBox, kCylinder, kSphere } shape = Shape::kBox;
  Vec3 center;
  Vec3 half;          // box half extents (local x, y, z); cylinder: (radius, half height, -)
  double yaw = 0;     // box only
  double radius = 0;  // sphere
  int material = 0;
};

struct GroundLayout {
  double height = 1.5;       // camera height above the ground (ground plane y = height)
  double road_center = 0.0;  // x of the road's centre line
  double road_half = 4.0;    // half width of the road
  double pavement = 3.0;     // pavement width beyond each kerb
  double dash_length = 3.0, dash_gap = 6.0;
  int asphalt = 0, marking = 0, paving = 0, grass = 0;  // material indices
};

struct Scene {
  std::vector<Material> materials;
  std::vector<Primitive> primitives;
  GroundLayout ground;
  Vec3 light;  // unit vector towards the light
  double ambient = 0.35;
  Vec3 sky_horizon{0.75, 0.82, 0.9}, sky_zenith{0.35, 0.55, 0.85};
  uint32_t sky_seed = 0;
};

// What a scene looks like. Streets teach a domain; objects and rooms teach matching itself:
// shapes of any size, texture and depth in front of a background (FlyingThings-like), and
// interiors with plain walls, floors and furniture (the untextured surfaces real rooms have);
// shelves the horizontal structure a horizontal pair cannot match (shelving, railings, blinds).
enum class SceneFamily { kStreet, kObjects, kRoom, kShelves };

// A random scene; `horizontal_fov` (radians) places the near objects inside the view.
Scene generate_scene(std::mt19937_64& rng, double horizontal_fov,
                     SceneFamily family = SceneFamily::kStreet);

}  // namespace tristereo::synth
