#include "data/synthetic/texture.h"

#include <algorithm>
#include <cmath>

namespace tristereo::synth {

namespace {

uint32_t hash3(int64_t x, int64_t y, int64_t z, uint32_t seed) {
  uint64_t h = static_cast<uint64_t>(x) * 0x9E3779B97F4A7C15ull ^
               static_cast<uint64_t>(y) * 0xC2B2AE3D27D4EB4Full ^
               static_cast<uint64_t>(z) * 0x165667B19E3779F9ull ^ (uint64_t{seed} << 17);
  h ^= h >> 33;
  h *= 0xFF51AFD7ED558CCDull;
  h ^= h >> 33;
  h *= 0xC4CEB9FE1A85EC53ull;
  h ^= h >> 33;
  return static_cast<uint32_t>(h);
}

double lattice(int64_t x, int64_t y, int64_t z, uint32_t seed) {
  return hash3(x, y, z, seed) * (1.0 / 4294967295.0);
}

double smooth(double t) { return t * t * (3 - 2 * t); }

Vec3 mix(const Vec3& a, const Vec3& b, double t) { return a * (1 - t) + b * t; }

// A filtered square wave: 1 inside [0, duty) of each unit period, edges blurred by `width`
// (periods), so that stripes and mortar lines do not alias.
double filtered_pulse(double x, double duty, double width) {
  width = std::max(width, 1e-4);
  if (width >= 1.0) return duty;  // many periods per pixel: the average
  auto integral = [&](double t) {
    const double f = std::floor(t);
    return f * duty + std::min(t - f, duty);
  };
  return (integral(x + width / 2) - integral(x - width / 2)) / width;
}

// The two coordinates that run along a surface with this normal.
void surface_axes(const Vec3& p, const Vec3& n, double& u, double& v) {
  const double ax = std::abs(n.x), ay = std::abs(n.y), az = std::abs(n.z);
  if (ax >= ay && ax >= az) {
    u = p.z;
    v = p.y;
  } else if (ay >= az) {
    u = p.x;
    v = p.z;
  } else {
    u = p.x;
    v = p.y;
  }
}

}  // namespace

double value_noise(const Vec3& p, uint32_t seed) {
  const double fx = std::floor(p.x), fy = std::floor(p.y), fz = std::floor(p.z);
  const auto ix = static_cast<int64_t>(fx), iy = static_cast<int64_t>(fy),
             iz = static_cast<int64_t>(fz);
  const double tx = smooth(p.x - fx), ty = smooth(p.y - fy), tz = smooth(p.z - fz);
  double c[2][2];
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy) {
      const double a = lattice(ix, iy + dy, iz + dz, seed);
      const double b = lattice(ix + 1, iy + dy, iz + dz, seed);
      c[dz][dy] = a + (b - a) * tx;
    }
  const double y0 = c[0][0] + (c[0][1] - c[0][0]) * ty;
  const double y1 = c[1][0] + (c[1][1] - c[1][0]) * ty;
  return y0 + (y1 - y0) * tz;
}

double fractal_noise(const Vec3& p, uint32_t seed, double footprint, int octaves) {
  double sum = 0, weight_sum = 0, amplitude = 1, frequency = 1;
  for (int o = 0; o < octaves; ++o) {
    // Fade an octave as its wavelength (1 / frequency) nears two pixels.
    const double fade = std::clamp(1.0 / (frequency * footprint) / 2.0 - 1.0, 0.0, 1.0);
    const double n = value_noise(p * frequency, seed + 101u * o);
    sum += amplitude * (0.5 + fade * (n - 0.5));
    weight_sum += amplitude;
    amplitude *= 0.5;
    frequency *= 2.0;
  }
  return sum / weight_sum;
}

Vec3 albedo(const Material& m, const Vec3& world_p, const Vec3& n, double footprint) {
  const double s = m.scale;
  const Vec3 p = world_p * (1.0 / s);
  const double fp = footprint / s;  // footprint in feature units
  switch (m.pattern) {
    case Pattern::kFlat: {
      // A faint large-scale variation only: nearly texture-free.
      const double t = value_noise(p * 0.05, m.seed);
      return mix(m.colour_a, m.colour_a * 0.9, t);
    }
    case Pattern::kNoise:
      return mix(m.colour_a, m.colour_b, fractal_noise(p, m.seed, fp));
    case Pattern::kStripes: {
      double u, v;
      surface_axes(p, n, u, v);
      const double t = filtered_pulse(u + 0.3 * value_noise(p * 0.5, m.seed), 0.5, fp);
      return mix(m.colour_a, m.colour_b, t) * (0.9 + 0.2 * fractal_noise(p * 4, m.seed, fp * 4));
    }
    case Pattern::kBands: {
      // Bands along the world's y whatever the surface's orientation, of irregular widths (a
      // noise along y shifts them by up to a band), a faint grain on them.
      const double u = p.y + value_noise(Vec3{0.0, p.y * 0.35, 0.0}, m.seed);
      const double t = filtered_pulse(u, 0.5, fp);
      return mix(m.colour_a, m.colour_b, t) * (0.9 + 0.2 * fractal_noise(p * 4, m.seed, fp * 4));
    }
    case Pattern::kChecker: {
      double u, v;
      surface_axes(p, n, u, v);
      const double a = filtered_pulse(u, 0.5, fp), b = filtered_pulse(v, 0.5, fp);
      const double t = a * (1 - b) + b * (1 - a);
      return mix(m.colour_a, m.colour_b, t);
    }
    case Pattern::kBricks: {
      double u, v;
      surface_axes(p, n, u, v);
      const double row = std::floor(v * 2.0);
      const double shift = std::fmod(row, 2.0) == 0 ? 0.0 : 0.5;
      // Mortar: thin lines between rows (every half unit) and between bricks in a row.
      const double in_row = filtered_pulse(v * 2.0, 0.88, fp * 2.0);
      const double in_col = filtered_pulse(u + shift, 0.94, fp);
      const double brick = in_row * in_col;
      const double tone = value_noise({std::floor(u + shift), row, 0.0}, m.seed);
      const Vec3 colour = mix(m.colour_a, m.colour_b, tone) *
                          (0.85 + 0.3 * fractal_noise(p * 3, m.seed + 7, fp * 3));
      return mix(Vec3{0.7, 0.7, 0.68}, colour, brick);
    }
    case Pattern::kWindows: {
      double u, v;
      surface_axes(p, n, u, v);
      const Vec3 wall = mix(m.colour_a, m.colour_b, fractal_noise(p * 2, m.seed, fp * 2));
      const double window = filtered_pulse(u, 0.45, fp) * filtered_pulse(v, 0.55, fp);
      const double glass_tone = value_noise({std::floor(u), std::floor(v), 1.0}, m.seed);
      const Vec3 glass = mix(Vec3{0.08, 0.1, 0.14}, Vec3{0.35, 0.42, 0.5}, glass_tone);
      return mix(wall, glass, window);
    }
  }
  return m.colour_a;
}

}  // namespace tristereo::synth
