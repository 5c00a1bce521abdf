#include "data/middlebury_views.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "data/data_test_util.h"
#include "test_util.h"

namespace tristereo {
namespace {

// A fronto-parallel textured plane seen by seven views one step apart: view k matches view1 at
// x - (k - 1) * g / 8 (the 2005/2006 convention at half size, disp1 = disp5 = g), so every
// triple's ground truth is known by construction.
void write_plane_set(const std::filesystem::path& dir, int g) {
  std::filesystem::create_directories(dir);
  const int rows = 48, cols = 96, step = g / 8;
  cv::Mat texture(rows, cols + 6 * step, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(texture, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(texture, texture, cv::Size(0, 0), 1.0);
  for (int k = 0; k < 7; ++k) {
    // view_k(x) = view1(x + (k - 1) * step); view0 reads one step to the left of view1.
    const int x0 = (k - 1) * step + step;
    cv::imwrite((dir / ("view" + std::to_string(k) + ".png")).string(),
                texture(cv::Rect(x0, 0, cols, rows)));
  }
  const cv::Mat disp(rows, cols, CV_8U, cv::Scalar(g));
  cv::imwrite((dir / "disp1.png").string(), disp);
  cv::imwrite((dir / "disp5.png").string(), disp);
}

TEST(MiddleburyViews, SupervisedTriplesOfAPlaneHaveTheConstructedDisparity) {
  testing::TempDir tmp;
  write_plane_set(tmp.path() / "Plane", 64);  // 8 px per view step
  auto data = make_middlebury_views_dataset(tmp.path().string(), {"Plane"},
                                            MiddleburyTriples::kSupervised, 2.0);
  ASSERT_EQ(data->size(), 4u);  // (1,3,5), (1,2,3), mirrored (5,3,1), (5,4,3)
  for (size_t i = 0; i < data->size(); ++i) {
    const Sample s = data->get(i);
    ASSERT_TRUE(s.has_ground_truth()) << s.id;
    const bool half =
        s.id.find("v123") != std::string::npos || s.id.find("v543") != std::string::npos;
    EXPECT_FLOAT_EQ(s.disparity.value.at<float>(10, 50), half ? 16.f : 32.f) << s.id;
    // The disparity explains both other views; a wrong mirror or scale would not.
    const cv::Mat inner = cv::Mat::zeros(s.disparity.valid.size(), CV_8U);
    inner(cv::Rect(40, 4, 52, 40)).setTo(1);
    EXPECT_LT(testing::mean_abs_difference(
                  s.left, testing::warp_to_left(s.right, s.disparity.value, 1), inner),
              0.01)
        << s.id;
    EXPECT_LT(testing::mean_abs_difference(
                  s.left, testing::warp_to_left(s.middle, s.disparity.value, 0.5), inner),
              0.01)
        << s.id;
  }
}

TEST(MiddleburyViews, SelfSupervisedTriplesAreEveryEquallySpacedTripleAndItsMirror) {
  testing::TempDir tmp;
  write_plane_set(tmp.path() / "Plane", 32);
  auto data = make_middlebury_views_dataset(tmp.path().string(), {},
                                            MiddleburyTriples::kSelfSupervised, 2.0);
  EXPECT_EQ(data->size(), 18u);  // 2 x (5 + 3 + 1)
  for (size_t i = 0; i < data->size(); ++i) EXPECT_FALSE(data->get(i).has_ground_truth());
}

TEST(MiddleburyViews, AllTriplesAreTheSelfSupervisedListWithTheSupervisedFourLabelled) {
  testing::TempDir tmp;
  write_plane_set(tmp.path() / "Plane", 64);
  auto all =
      make_middlebury_views_dataset(tmp.path().string(), {"Plane"}, MiddleburyTriples::kAll, 2.0);
  auto supervised = make_middlebury_views_dataset(tmp.path().string(), {"Plane"},
                                                  MiddleburyTriples::kSupervised, 2.0);
  ASSERT_EQ(all->size(), 18u);
  std::map<std::string, Sample> truth;
  for (size_t i = 0; i < supervised->size(); ++i) {
    Sample s = supervised->get(i);
    truth.emplace(s.id, s);
  }
  size_t labelled = 0;
  for (size_t i = 0; i < all->size(); ++i) {
    const Sample s = all->get(i);
    auto it = truth.find(s.id);
    ASSERT_EQ(s.has_ground_truth(), it != truth.end()) << s.id;
    if (it == truth.end()) continue;
    ++labelled;
    EXPECT_EQ(cv::norm(s.disparity.value, it->second.disparity.value, cv::NORM_INF), 0) << s.id;
    EXPECT_EQ(cv::norm(s.left, it->second.left, cv::NORM_INF), 0) << s.id;
  }
  EXPECT_EQ(labelled, 4u);
}

TEST(MiddleburyViews, MissingViewsAndBadNamesAreErrorsThatNameThem) {
  testing::TempDir tmp;
  write_plane_set(tmp.path() / "Plane", 32);
  std::filesystem::remove(tmp.path() / "Plane" / "view6.png");
  try {
    make_middlebury_views_dataset(tmp.path().string(), {"Plane"}, MiddleburyTriples::kSupervised,
                                  2.0);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("Plane"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_middlebury_triples("supervise"), Error);
}

TEST(MiddleburyViews, RealSetsOfTheSharedDataExplainTheirViews) {
  const std::string root = testing::source_path("../shared/data");
  if (!std::filesystem::is_directory(root + "/middlebury2006/Baby2")) {
    GTEST_SKIP() << root << " is not here";
  }
  for (const std::string set : {"middlebury2006/Baby2", "middlebury2005/Books"}) {
    auto data = make_middlebury_views_dataset(root, {set}, MiddleburyTriples::kSupervised, 2.0);
    ASSERT_EQ(data->size(), 4u);
    for (size_t i = 0; i < data->size(); ++i) {
      testing::expect_ground_truth_explains_views(data->get(i), 2.0, true);
    }
  }
}

}  // namespace
}  // namespace tristereo
