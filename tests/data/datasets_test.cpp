#include "data/datasets.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "data/data_test_util.h"
#include "data/image_io.h"
#include "data/list_file.h"
#include "test_util.h"

namespace tristereo {
namespace {

std::string samples(const std::string& rel) { return testing::source_path("data/samples/" + rel); }

TEST(Datasets, MiddleburyArtAndTsukubaGroundTruthExplainsTheViews) {
  auto mb = make_middlebury_dataset(samples("middlebury2005"), "", 2.0);
  ASSERT_EQ(mb->size(), 1u);
  const Sample art = mb->get(0);
  EXPECT_EQ(art.id, "Art");
  EXPECT_EQ(art.left.rows, 555);
  double lo, hi;
  cv::minMaxLoc(art.disparity.value, &lo, &hi, nullptr, nullptr, art.disparity.valid);
  EXPECT_GT(lo, 3.0);
  EXPECT_LT(hi, 120.0);
  testing::expect_ground_truth_explains_views(art, 2.0, true);

  auto ts = make_middlebury_dataset(samples("middlebury2001"), "", 2.0);
  const Sample tsukuba = ts->get(0);
  EXPECT_EQ(tsukuba.left.cols, 384);
  EXPECT_NEAR(cv::mean(tsukuba.disparity.valid)[0], 0.79, 0.03);  // ~21 % unknown border
  testing::expect_ground_truth_explains_views(tsukuba, 2.0, true);
}

TEST(Datasets, EveryMiddlebury2005SetOfTheSharedData) {
  const std::string root = testing::source_path("../shared/data/middlebury2005");
  if (!std::filesystem::is_directory(root)) GTEST_SKIP() << root << " is not here";
  auto mb = make_middlebury_dataset(root, "", 2.0);
  EXPECT_EQ(mb->size(), 6u);
  for (size_t i = 0; i < mb->size(); ++i)
    testing::expect_ground_truth_explains_views(mb->get(i), 2.0, true);
}

// The warp with the ground truth as scaled for the views beats it scaled by a quarter more or
// less: the scale is the views' spacing, not only roughly right.
double warp_error(const Sample& s, const cv::Mat& view, double factor) {
  return testing::mean_abs_difference(
      s.left, testing::warp_to_left(view, s.disparity.value, factor), s.disparity.valid);
}

TEST(Datasets, MiddleburyViewsOfAnotherRigScaleTheGroundTruthByTheirSpacing) {
  EXPECT_EQ(middlebury_views_ratio(parse_middlebury_views("1,2,5")), 4.0);
  EXPECT_EQ(middlebury_views_ratio(parse_middlebury_views("1,3,4")), 1.5);
  for (const char* bad : {"1,3", "2,3,5", "1,5,3", "1,3,7", "1,3,5x", "1;3;5", ""}) {
    EXPECT_THROW(parse_middlebury_views(bad), Error) << bad;
  }
  EXPECT_THROW(make_middlebury_dataset(samples("middlebury2001"), "", 2.0, {}, {1, 2, 5}), Error);

  const std::string root = testing::source_path("../shared/data/middlebury2005");
  if (!std::filesystem::is_directory(root + "/Art")) GTEST_SKIP() << root << "/Art is not here";
  const Sample base = make_middlebury_dataset(root, "", 2.0, {"Art"})->get(0);
  for (const MiddleburyViews& v :
       {MiddleburyViews{1, 2, 5}, MiddleburyViews{1, 3, 6}, MiddleburyViews{1, 2, 4}}) {
    const Sample s = make_middlebury_dataset(root, "", 2.0, {"Art"}, v)->get(0);
    const double r = middlebury_views_ratio(v);
    // The wide pair spans (right - 1) of the four spacings of disp1.
    EXPECT_NEAR(cv::norm(s.disparity.value * 4.0 / (v.right - 1), base.disparity.value,
                         cv::NORM_INF, base.disparity.valid),
                0, 1e-4);
    testing::expect_ground_truth_explains_views(s, r, true);
    for (const auto& [view, factor] : {std::pair{s.right, 1.0}, std::pair{s.middle, 1.0 / r}}) {
      const double right = warp_error(s, view, factor);
      EXPECT_LT(right, warp_error(s, view, 1.25 * factor)) << v.middle << v.right;
      EXPECT_LT(right, warp_error(s, view, 0.8 * factor)) << v.middle << v.right;
    }
  }
}

TEST(Datasets, KittiBinocularFromItsListFile) {
  auto kitti = make_kitti_dataset(samples("kitti2015/training"),
                                  samples("kitti2015/training/kitti_sample.txt"));
  ASSERT_EQ(kitti->size(), 1u);
  const Sample s = kitti->get(0);
  EXPECT_TRUE(s.binocular);
  EXPECT_EQ(s.size(), cv::Size(1242, 375));
  EXPECT_EQ(cv::norm(s.middle, s.right, cv::NORM_INF), 0);  // right fed as middle
  EXPECT_NEAR(cv::mean(s.disparity.valid)[0], 0.19, 0.03);
  testing::expect_ground_truth_explains_views(s, 1.0, false);
}

TEST(Datasets, ListFileErrorsNameTheFileAndLine) {
  testing::TempDir dir;
  std::ofstream(dir.file("l.txt")) << "# comment\n\nLeft/a.png Middle/a.png Right/a.png\nx y\n";
  try {
    read_list_file(dir.file("l.txt"), 3, 4, "Left Middle Right [Disparity]");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("l.txt:4: expected 3-4 fields"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(read_list_file(dir.file("missing.txt"), 1, 1, "x"), Error);
  std::ofstream(dir.file("empty.txt")) << "# nothing\n";
  EXPECT_THROW(read_list_file(dir.file("empty.txt"), 1, 1, "x"), Error);
}

TEST(Datasets, MissingFilesAndSizeMismatchNameTheListLine) {
  testing::TempDir dir;
  const auto root = dir.path();
  std::filesystem::create_directories(root / "Left");
  std::filesystem::create_directories(root / "Middle");
  std::filesystem::create_directories(root / "Right");
  cv::imwrite((root / "Left/a.png").string(), cv::Mat(8, 8, CV_8UC3, cv::Scalar::all(9)));
  cv::imwrite((root / "Middle/a.png").string(), cv::Mat(8, 6, CV_8UC3, cv::Scalar::all(9)));
  cv::imwrite((root / "Right/a.png").string(), cv::Mat(8, 8, CV_8UC3, cv::Scalar::all(9)));
  std::ofstream(dir.file("list.txt"))
      << "Left/a.png Middle/a.png Right/a.png\nLeft/a.png Middle/a.png Right/b.png\n";
  auto ds = make_carla_dataset(root.string(), dir.file("list.txt"));
  ASSERT_EQ(ds->size(), 2u);
  try {
    ds->get(0);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("list.txt:1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("differ in size"), std::string::npos) << e.what();
  }
  try {
    ds->get(1);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("list.txt:2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("Right/b.png"), std::string::npos) << e.what();
  }
}

TEST(Datasets, EisatsAndFolderLayouts) {
  testing::TempDir dir;
  for (int f = 0; f < 2; ++f)
    for (int c = 0; c < 3; ++c) {
      cv::Mat raw(6, 8, CV_16UC1);
      cv::randu(raw, 0, 1024);
      cv::imwrite(dir.file(cv::format("img_%02d_c%d.pgm", f, c)), raw);
    }
  std::ofstream(dir.file("eisats.txt")) << "img_00_c0.pgm img_00_c1.pgm img_00_c2.pgm\n"
                                        << "img_01_c0.pgm img_01_c1.pgm img_01_c2.pgm\n";
  auto e = make_eisats_dataset(dir.path().string(), dir.file("eisats.txt"));
  const Sample s = e->get(1);
  EXPECT_FALSE(s.has_ground_truth());
  double lo, hi;
  cv::minMaxLoc(s.left.reshape(1), &lo, &hi);
  EXPECT_EQ(lo, 0.0);
  EXPECT_EQ(hi, 1.0);
  auto f = make_folder_dataset(dir.path().string(), "img_*_{view}.pgm", {"c0", "c1", "c2"});
  ASSERT_EQ(f->size(), 2u);
  EXPECT_EQ(f->get(0).id, "img_00_c0");
  EXPECT_THROW(make_folder_dataset(dir.path().string(), "*_{view}.png", {"a", "b", "c"}), Error);
  EXPECT_THROW(make_folder_dataset(dir.path().string(), "no_placeholder", {"a", "b", "c"}), Error);
}

// A rig's recorded frames: the views by folder, frames by file name in order; no middle/ makes
// stereo pairs; a frame without its other views is an error naming the file.
TEST(Datasets, FramesOfARigByFolderAndName) {
  namespace fs = std::filesystem;
  testing::TempDir dir;
  std::map<std::string, cv::Mat> written;
  for (const char* view : {"left", "middle", "right"}) {
    fs::create_directories(dir.file(std::string("f/") + view));
    for (const char* name : {"b.png", "a.png"}) {
      cv::Mat image(6, 8, CV_8UC3);
      cv::randu(image, 0, 256);
      const std::string path = dir.file(std::string("f/") + view + "/" + name);
      cv::imwrite(path, image);
      written[path] = image;
    }
  }
  // Beside the frames, what a file manager and a user leave: not frames.
  for (const char* other : {"f/left/.a.png.swp", "f/left/.DS_Store", "f/left/notes.txt"}) {
    std::ofstream(dir.file(other)) << "not an image";
  }
  auto frames = make_frames_dataset(dir.file("f"));
  ASSERT_EQ(frames->size(), 2u);
  const Sample a = frames->get(0);
  EXPECT_EQ(a.id, "a");
  EXPECT_FALSE(a.binocular);
  EXPECT_FALSE(a.has_ground_truth());
  for (auto [view, name] :
       {std::pair{&a.left, "left"}, std::pair{&a.middle, "middle"}, std::pair{&a.right, "right"}}) {
    EXPECT_EQ(
        cv::norm(*view, read_image(dir.file(std::string("f/") + name + "/a.png")), cv::NORM_INF), 0)
        << name;
  }
  EXPECT_EQ(frames->get(1).id, "b");
  fs::remove_all(dir.file("f/middle"));
  const Sample pair = make_frames_dataset(dir.file("f"))->get(1);
  EXPECT_TRUE(pair.binocular);
  EXPECT_EQ(pair.middle.data, pair.right.data);
  fs::remove(dir.file("f/right/b.png"));
  EXPECT_THROW(
      {
        try {
          make_frames_dataset(dir.file("f"));
        } catch (const Error& e) {
          EXPECT_NE(std::string(e.what()).find("right/b.png: missing"), std::string::npos)
              << e.what();
          throw;
        }
      },
      Error);
  EXPECT_THROW(make_frames_dataset(dir.file("nothing")), Error);
}

TEST(Datasets, CropsCutEveryViewAndTheGroundTruthAlike) {
  auto mb = make_middlebury_dataset(samples("middlebury2005"), "", 2.0);
  const Sample s = mb->get(0);
  std::mt19937_64 rng(3);
  const cv::Rect w = random_window(s.size(), 256, 512, rng);
  EXPECT_EQ(w.size(), cv::Size(512, 256));
  const Sample c = s.crop(w);
  EXPECT_EQ(cv::norm(c.right, s.right(w), cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(c.disparity.value, s.disparity.value(w), cv::NORM_INF), 0);
  EXPECT_EQ(bottom_right_window({1000, 600}, 512, 960), cv::Rect(40, 88, 960, 512));
  EXPECT_EQ(bottom_right_window({100, 60}, 512, 960), cv::Rect(0, 0, 100, 60));
  DatasetOptions unknown;
  unknown.kind = "nope";
  EXPECT_THROW(make_dataset(unknown), Error);
}

}  // namespace
}  // namespace tristereo
