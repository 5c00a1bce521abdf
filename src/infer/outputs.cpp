#include "infer/outputs.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/error.h"
#include "core/file_util.h"
#include "core/output_target.h"
#include "data/image_io.h"
#include "data/pfm.h"
#include "infer/color_map.h"

#include <algorithm>
#include <filesystem>

namespace tristereo {

cv::Mat depth_from_disparity(const cv::Mat& disparity, const RigGeometry& rig) {
  cv::Mat depth(disparity.size(), CV_32F);
  for (int y = 0; y < disparity.rows; ++y) {
    const float* d = disparity.ptr<float>(y);
    float* z = depth.ptr<float>(y);
    for (int x = 0; x < disparity.cols; ++x) z[x] = static_cast<float>(rig.depth(d[x]));
  }
  return depth;
}

int64_t write_point_cloud_ply(const std::string& path, const cv::Mat& disparity,
                              const cv::Mat& left, const RigGeometry& rig, double max_depth) {
  if (left.size() != disparity.size() || left.type() != CV_32FC3) {
    throw Error(path + ": point cloud needs the Left image at the disparity's size");
  }
  std::string body;
  int64_t count = 0;
  for (int y = 0; y < disparity.rows; ++y) {
    const float* d = disparity.ptr<float>(y);
    const cv::Vec3f* c = left.ptr<cv::Vec3f>(y);
    for (int x = 0; x < disparity.cols; ++x) {
      const RigGeometry::Point point = rig.point(x, y, d[x]);
      if (point.z <= 0 || point.z > max_depth) continue;
      const float p[3] = {static_cast<float>(point.x), static_cast<float>(point.y),
                          static_cast<float>(point.z)};
      char rec[15];
      std::memcpy(rec, p, 12);  // x86 and ARM are little-endian, as the header says
      for (int k = 0; k < 3; ++k) {
        rec[12 + k] = static_cast<char>(cv::saturate_cast<uint8_t>(c[x][k] * 255.0f + 0.5f));
      }
      body.append(rec, 15);
      ++count;
    }
  }
  const std::string header =
      "ply\nformat binary_little_endian 1.0\n"
      "comment tristereo point cloud, metres, Left camera frame "
      "(x right, y down, z forward)\n"
      "element vertex " +
      std::to_string(count) +
      "\nproperty float x\nproperty float y\nproperty float z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      "end_header\n";
  write_file_atomically(path, header + body);
  return count;
}

void make_output_folder(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (!std::filesystem::is_directory(dir)) {
    throw Error(dir + ": cannot create the output folder (" +
                (ec ? ec.message() : "a file of that name is in the way") + ")");
  }
  if (::access(dir.c_str(), W_OK | X_OK) != 0) {
    throw Error(dir + ": the output folder is not writable (" + std::strerror(errno) + ")");
  }
}

std::vector<std::string> write_prediction(const std::string& dir, const cv::Mat& left,
                                          const cv::Mat& disparity, const RigGeometry* rig,
                                          const OutputOptions& o, const cv::Mat& confidence) {
  make_output_folder(dir);
  const std::filesystem::path d(dir);
  std::vector<std::string> written;
  // 0 = no estimate (a masked or unmatched pixel): 0 in the PNG, black in the colour map.
  const DisparityMap map{disparity, (disparity > 0) / 255};
  auto file = [&](const char* name) {
    written.push_back((d / name).string());
    return written.back();
  };
  if (o.pfm) write_pfm(file("disparity.pfm"), disparity);
  if (o.png) write_disparity_kitti_png(file("disparity.png"), map);
  if (o.color)
    write_png(file("disparity_color.png"), colorize_disparity_with_legend(map, o.color_max));
  if (rig) {
    if (o.depth) write_pfm(file("depth.pfm"), depth_from_disparity(disparity, *rig));
    if (o.ply) write_point_cloud_ply(file("points.ply"), disparity, left, *rig, o.max_depth);
  }
  if (!confidence.empty() && o.pfm) write_pfm(file("confidence.pfm"), confidence);
  return written;
}

std::vector<std::string> remove_stale_outputs(const std::string& dir,
                                              const std::vector<std::string>& written) {
  static const char* const kOutputs[] = {"disparity.pfm", "disparity.png", "disparity_color.png",
                                         "depth.pfm",     "points.ply",    "confidence.pfm",
                                         "error.png"};
  std::vector<std::string> removed;
  for (const char* name : kOutputs) {
    const std::filesystem::path path = std::filesystem::path(dir) / name;
    const bool kept = std::find(written.begin(), written.end(), path.string()) != written.end();
    std::error_code ec;
    // Only a regular file that is not one of the run's inputs is an earlier output.
    if (kept || !removable_output(path.string())) continue;
    if (!std::filesystem::remove(path, ec) || ec) {
      throw Error(path.string() + ": cannot remove the earlier run's output (" + ec.message() +
                  ")");
    }
    removed.push_back(path.string());
  }
  return removed;
}

}  // namespace tristereo
