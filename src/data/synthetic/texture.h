#pragma once

#include <cstdint>

#include "data/synthetic/scene.h"

namespace tristereo::synth {

// Smooth value noise in [0, 1] at a 3D point; deterministic in (p, seed).
double value_noise(const Vec3& p, uint32_t seed);

// Fractal noise with octaves finer than `footprint` (the pixel's size on the surface, metres)
// faded out: texture detail below the pixel size would alias.
double fractal_noise(const Vec3& p, uint32_t seed, double footprint, int octaves = 4);

// Albedo of `material` at surface point `p` (object-local for boxes), filtered to `footprint`.
Vec3 albedo(const Material& material, const Vec3& p, const Vec3& normal, double footprint);

}  // namespace tristereo::synth
