#include "data/synthetic/generator.h"

#include <cmath>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/file_util.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "core/seed.h"
#include "data/disparity_io.h"
#include "data/image_io.h"
#include "data/synthetic/ray_tracer.h"
#include "data/synthetic/texture.h"

namespace fs = std::filesystem;

namespace tristereo {

using synth::Hit;
using synth::RayTracer;
using synth::Scene;
using synth::Vec3;

namespace {

// Per-camera photometric differences of a real rig.
struct Sensor {
  double gain = 1, offset = 0;
  double offset_rgb[3] = {0, 0, 0};
};

Vec3 shade(const Scene& scene, const RayTracer& tracer, const Hit& hit, const Vec3& dir,
           double focal) {
  const double dist = hit.t * dir.norm();
  const double cos_in = std::max(std::abs(hit.normal.dot(dir.normalized())), 0.15);
  const double footprint = dist / focal / cos_in;
  const Vec3 a = hit.material < 0 ? tracer.ground_albedo(hit.point, footprint)
                                  : synth::albedo(scene.materials[hit.material], hit.local,
                                                  hit.normal, footprint);
  const double diffuse = std::max(0.0, hit.normal.dot(scene.light));
  return a * (scene.ambient + (1 - scene.ambient) * diffuse);
}

Vec3 sky(const Scene& scene, const Vec3& dir) {
  const Vec3 u = dir.normalized();
  const double up = std::clamp(-u.y, 0.0, 1.0);
  const Vec3 base = scene.sky_horizon * (1 - up) + scene.sky_zenith * up;
  // Soft clouds, a function of direction only (infinitely far: identical in every view).
  const double cloud =
      synth::fractal_noise(Vec3{u.x * 6, u.y * 12, u.z * 6}, scene.sky_seed, 0.01, 3);
  const double c = std::clamp((cloud - 0.55) * 3.0, 0.0, 1.0) * 0.5;
  return base * (1 - c) + Vec3{0.95, 0.95, 0.97} * c;
}

struct CameraView {
  double x;        // camera centre on the horizontal baseline
  double y;        // on the vertical one (a Top camera: negative, y grows downwards)
  double z;        // and along the optical axis (a sequence's frame)
  cv::Mat colour;  // CV_32FC3
  cv::Mat object;  // CV_32S, primary hit id (-2 sky, -1 ground)
  cv::Mat depth;   // CV_64F, primary hit z
};

// Renders one camera: a ray through each pixel centre, and s x s rays where the primary hits
// differ from a neighbour (object edges, depth jumps), averaged.
void render_camera(const Scene& scene, const RayTracer& tracer, const SynthOptions& o,
                   const RigGeometry& rig, CameraView& view, int threads) {
  const int h = o.height, w = o.width;
  view.colour.create(h, w, CV_32FC3);
  view.object.create(h, w, CV_32S);
  view.depth.create(h, w, CV_64F);
  const Vec3 origin{view.x, view.y, view.z};
  auto ray_colour = [&](double u, double v, int* object, double* depth) {
    const Vec3 dir{(u - rig.cx) / rig.focal_px, (v - rig.cy) / rig.focal_px, 1.0};
    Hit hit;
    if (tracer.trace(origin, dir, hit)) {
      if (object) *object = hit.object;
      if (depth) *depth = hit.t;
      return shade(scene, tracer, hit, dir, rig.focal_px);
    }
    if (object) *object = -2;
    if (depth) *depth = 0;
    return sky(scene, dir);
  };
  parallel_for(h, threads, [&](int64_t y) {
    auto* c = view.colour.ptr<cv::Vec3f>(static_cast<int>(y));
    auto* id = view.object.ptr<int>(static_cast<int>(y));
    auto* z = view.depth.ptr<double>(static_cast<int>(y));
    for (int x = 0; x < w; ++x) {
      const Vec3 col = ray_colour(x, static_cast<double>(y), &id[x], &z[x]);
      c[x] = cv::Vec3f(static_cast<float>(col.x), static_cast<float>(col.y),
                       static_cast<float>(col.z));
    }
  });
  const int s = std::max(1, o.supersample);
  if (s == 1) return;
  parallel_for(h, threads, [&](int64_t yy) {
    const int y = static_cast<int>(yy);
    auto* c = view.colour.ptr<cv::Vec3f>(y);
    for (int x = 0; x < w; ++x) {
      const int id = view.object.at<int>(y, x);
      const double z = view.depth.at<double>(y, x);
      bool edge = false;
      for (const auto& [dy, dx] : {std::pair{0, 1}, {0, -1}, {1, 0}, {-1, 0}}) {
        const int ny = y + dy, nx = x + dx;
        if (ny < 0 || ny >= h || nx < 0 || nx >= w) continue;
        const double nz = view.depth.at<double>(ny, nx);
        if (view.object.at<int>(ny, nx) != id || std::abs(nz - z) > 0.05 * std::max(z, nz)) {
          edge = true;
          break;
        }
      }
      if (!edge) continue;
      Vec3 sum{0, 0, 0};
      for (int sy = 0; sy < s; ++sy)
        for (int sx = 0; sx < s; ++sx) {
          sum = sum +
                ray_colour(x - 0.5 + (sx + 0.5) / s, y - 0.5 + (sy + 0.5) / s, nullptr, nullptr);
        }
      sum = sum * (1.0 / (s * s));
      c[x] = cv::Vec3f(static_cast<float>(sum.x), static_cast<float>(sum.y),
                       static_cast<float>(sum.z));
    }
  });
}

// Gain, offset and Gaussian noise, quantised to 8 bit as a camera writes it.
void apply_sensor(cv::Mat& image, const Sensor& sensor, double sigma, uint64_t seed) {
  for (int y = 0; y < image.rows; ++y) {
    std::mt19937_64 rng(mix_seed(seed, static_cast<uint64_t>(y)));
    std::normal_distribution<float> noise(0.0f, static_cast<float>(sigma));
    auto* p = image.ptr<cv::Vec3f>(y);
    for (int x = 0; x < image.cols; ++x) {
      for (int k = 0; k < 3; ++k) {
        const double v = sensor.gain * p[x][k] + sensor.offset + sensor.offset_rgb[k] +
                         (sigma > 0 ? noise(rng) : 0.0f);
        p[x][k] = static_cast<float>(std::round(std::clamp(v, 0.0, 1.0) * 255.0) / 255.0);
      }
    }
  }
}

}  // namespace

RigGeometry SynthOptions::rig() const {
  RigGeometry r;
  r.width = width;
  r.height = height;
  r.focal_px = focal > 0 ? focal : 0.5 * width / std::tan(fov_degrees * M_PI / 360.0);
  r.cx = (width - 1) / 2.0;
  r.cy = (height - 1) / 2.0;
  r.layout = layout;
  r.baseline_lr = baseline;
  if (layout == RigLayout::kLShaped) {
    r.baseline_lt = baseline / ratio;
  } else {
    r.baseline_lm = baseline / ratio;
  }
  return r;
}

void SynthOptions::validate() const {
  if (height < 16 || width < 16 || height > 8192 || width > 8192) {
    throw Error("synth: image size must be between 16 and 8192 pixels, got " +
                std::to_string(width) + "x" + std::to_string(height));
  }
  if (layout == RigLayout::kInline && !(ratio >= 1.0)) {
    throw Error("synth: --ratio must be >= 1 (Middle between Left and Right)");
  }
  if (!(ratio > 0 && ratio <= 64)) throw Error("synth: --ratio must be in (0, 64]");
  if (!(baseline > 0)) throw Error("synth: --baseline must be positive (metres)");
  if (focal < 0) throw Error("synth: --focal must be positive (pixels)");
  if (!(fov_degrees > 1 && fov_degrees < 170)) throw Error("synth: --fov must be in (1, 170)");
  if (supersample < 1 || supersample > 8) throw Error("synth: --supersample must be 1..8");
  if (!(split >= 0 && split <= 1)) throw Error("synth: --split must be in [0, 1]");
  if (noise_sigma < 0) throw Error("synth: --noise must not be negative");
  if (!(step >= 0 && step <= 10)) throw Error("synth: --step must be in [0, 10] metres a frame");
  if (family != "street" && family != "objects" && family != "room" && family != "shelves" &&
      family != "mixed" && family != "all") {
    throw Error("synth: --family '" + family +
                "': expected street, objects, room, shelves, mixed or all");
  }
}

namespace {

synth::SceneFamily scene_family(const std::string& family, std::mt19937_64& rng) {
  if (family == "objects") return synth::SceneFamily::kObjects;
  if (family == "room") return synth::SceneFamily::kRoom;
  if (family == "shelves") return synth::SceneFamily::kShelves;
  if (family == "mixed" || family == "all") {
    const int k = std::uniform_int_distribution<int>(0, family == "all" ? 3 : 2)(rng);
    return static_cast<synth::SceneFamily>(k);
  }
  return synth::SceneFamily::kStreet;
}

}  // namespace

SyntheticSample render_synthetic_sample(const SynthOptions& o, int64_t index, int threads) {
  o.validate();
  const RigGeometry rig = o.rig();
  // A sequence's frames share the first sample's scene and rig; the rig moves along z.
  std::mt19937_64 rng(mix_seed(o.seed, static_cast<uint64_t>(o.sequence ? 0 : index)));
  const double z0 = o.sequence ? o.step * static_cast<double>(index) : 0.0;
  const double fov = 2 * std::atan(0.5 * o.width / rig.focal_px);
  const synth::SceneFamily family = scene_family(o.family, rng);
  const Scene scene = synth::generate_scene(rng, fov, family);
  const RayTracer tracer(scene);

  // Left, the second camera (Middle on the row, or Top above Left), Right.
  const bool l_shaped = o.layout == RigLayout::kLShaped;
  CameraView views[3] = {
      {0.0, 0.0, z0, {}, {}, {}},
      {l_shaped ? 0.0 : rig.baseline_lm, l_shaped ? -rig.baseline_lt : 0.0, z0, {}, {}, {}},
      {rig.baseline_lr, 0.0, z0, {}, {}, {}}};
  for (CameraView& v : views) render_camera(scene, tracer, o, rig, v, threads);

  SyntheticSample out;
  out.sample.id = cv::format("%06lld", static_cast<long long>(index));
  // Ground truth of the Left pixel centres; occlusion by a ray from each other camera.
  DisparityMap& gt = out.sample.disparity;
  gt.value = cv::Mat::zeros(o.height, o.width, CV_32F);
  gt.valid = cv::Mat::zeros(o.height, o.width, CV_8U);
  out.occlusion = cv::Mat::zeros(o.height, o.width, CV_8U);
  parallel_for(o.height, threads, [&](int64_t yy) {
    const int y = static_cast<int>(yy);
    for (int x = 0; x < o.width; ++x) {
      const double z = views[0].depth.at<double>(y, x);
      if (z <= 0) continue;  // sky: invalid, 0
      const double d = rig.focal_px * rig.baseline_lr / z;
      gt.value.at<float>(y, x) = static_cast<float>(d);
      gt.valid.at<uint8_t>(y, x) = 1;
      const Vec3 p{(x - rig.cx) / rig.focal_px * z, (y - rig.cy) / rig.focal_px * z, z + z0};
      for (int k = 1; k < 3; ++k) {
        // Outside the other view: Middle and Right see the point shifted left, Top down.
        const double sx = rig.focal_px * views[k].x / z, sy = -rig.focal_px * views[k].y / z;
        bool hidden = x - sx < -0.5 || y + sy > o.height - 0.5;
        if (!hidden) {
          const Vec3 c{views[k].x, views[k].y, z0};
          Hit hit;
          hidden = tracer.trace(c, p - c, hit, 1e-9, 1.0 - 1e-5);
        }
        if (hidden) out.occlusion.at<uint8_t>(y, x) = 1;
      }
    }
  });
  // Each camera's own gain, offset and noise.
  std::uniform_real_distribution<double> gain(0.93, 1.07), offset(-0.03, 0.03), tint(-0.01, 0.01);
  cv::Mat* images[3] = {&out.sample.left, l_shaped ? &out.sample.top : &out.sample.middle,
                        &out.sample.right};
  for (int k = 0; k < 3; ++k) {
    Sensor s;
    const double g = gain(rng), off = offset(rng);
    double rgb[3];
    for (double& t : rgb) t = tint(rng);
    if (o.camera_variation) {
      s.gain = g;
      s.offset = off;
      std::copy(rgb, rgb + 3, s.offset_rgb);
    }
    apply_sensor(views[k].colour, s, o.noise_sigma, mix_seed(o.seed ^ 0x5EED, index * 3 + k));
    *images[k] = views[k].colour;
  }
  return out;
}

void write_synthetic_dataset(const SynthOptions& o, const std::string& out, int64_t count,
                             bool progress) {
  o.validate();
  if (count <= 0) throw Error("synth: --count must be positive");
  const char* second = o.layout == RigLayout::kLShaped ? "Top" : "Middle";
  for (const char* sub : {"Left", second, "Right", "Disparity", "Occlusion"}) {
    std::error_code ec;
    fs::create_directories(fs::path(out) / sub, ec);
    if (ec) throw Error(out + ": cannot create " + sub + "/ (" + ec.message() + ")");
  }
  std::unique_ptr<ProgressBar> bar;
  if (progress) bar = std::make_unique<ProgressBar>("synth", count, "samples");
  std::mutex bar_mutex;
  // Samples are independent: one per thread, each rendered single-threaded.
  parallel_for(count, o.threads, [&](int64_t i) {
    const SyntheticSample s = render_synthetic_sample(o, i, 1);
    const std::string name = s.sample.id;
    const fs::path root(out);
    write_png((root / "Left" / (name + ".png")).string(), s.sample.left);
    write_png((root / second / (name + ".png")).string(),
              s.sample.l_shaped() ? s.sample.top : s.sample.middle);
    write_png((root / "Right" / (name + ".png")).string(), s.sample.right);
    write_disparity_pfm((root / "Disparity" / (name + ".pfm")).string(), s.sample.disparity);
    cv::Mat mask = s.occlusion * 255;
    write_png((root / "Occlusion" / (name + ".png")).string(), mask);
    if (bar) {
      std::lock_guard<std::mutex> lock(bar_mutex);
      bar->advance();
    }
  });
  if (bar) bar->finish();
  const int64_t train =
      std::min<int64_t>(count, static_cast<int64_t>(std::llround(count * o.split)));
  std::string train_list, test_list;
  for (int64_t i = 0; i < count; ++i) {
    const std::string n = cv::format("%06lld", static_cast<long long>(i));
    const std::string line = "Left/" + n + ".png " + second + "/" + n + ".png Right/" + n +
                             ".png Disparity/" + n + ".pfm\n";
    (i < train ? train_list : test_list) += line;
  }
  write_file_atomically((fs::path(out) / "train.txt").string(), train_list);
  write_file_atomically((fs::path(out) / "test.txt").string(), test_list);
  write_rig((fs::path(out) / "rig.json").string(), o.rig());
  nlohmann::ordered_json j;
  j["generator"] = "tristereo synth";
  j["count"] = count;
  j["seed"] = o.seed;
  j["height"] = o.height;
  j["width"] = o.width;
  if (o.layout != RigLayout::kInline) j["layout"] = rig_layout_name(o.layout);
  j["ratio"] = o.ratio;
  j["family"] = o.family;
  j["baseline_lr"] = o.baseline;
  j["focal_px"] = o.rig().focal_px;
  j["supersample"] = o.supersample;
  j["noise_sigma"] = o.noise_sigma;
  j["camera_variation"] = o.camera_variation;
  if (o.sequence) j["sequence_step_m"] = o.step;
  j["disparity"] = "Disparity/*.pfm: float32, Left view, wide (LR) scale, 0 = sky (invalid)";
  j["occlusion"] =
      std::string("Occlusion/*.png: 255 = Left pixel not visible in ") + second + " or Right";
  write_file_atomically((fs::path(out) / "synth.json").string(), j.dump(2) + "\n");
}

namespace {

class SyntheticDataset : public Dataset {
 public:
  SyntheticDataset(const SynthOptions& o, int64_t count) : options_(o), count_(count) {
    o.validate();
  }
  size_t size() const override { return static_cast<size_t>(count_); }
  Sample get(size_t i) const override {
    return render_synthetic_sample(options_, static_cast<int64_t>(i), options_.threads).sample;
  }
  std::string kind() const override { return "synthetic"; }

 private:
  SynthOptions options_;
  int64_t count_;
};

}  // namespace

std::unique_ptr<Dataset> make_synthetic_dataset(const SynthOptions& options, int64_t count) {
  return std::make_unique<SyntheticDataset>(options, count);
}

}  // namespace tristereo
