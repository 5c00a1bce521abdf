#include "infer/network_loading.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "infer/bundled_data.h"

namespace tristereo {
namespace {

TEST(NetworkLoading, ALoaderSharedByThreadsLoadsOnce) {
  std::atomic<int> loads{0};
  const auto load = load_once([&] {
    ++loads;
    return TriStereoNet{nullptr};
  });
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) threads.emplace_back([&] { load(); });
  for (std::thread& t : threads) t.join();
  load();
  EXPECT_EQ(loads, 1);
}

// Which files the deployments run, as every front end decides it: the bundled pair and L-shaped
// weights beside the bundled weights, none beside a user's own (they serve every rig) unless
// pair weights are named; each read at its first use, once.
TEST(NetworkLoading, DeploymentNetworksAreTheBundledOnesOrTheNamedOnes) {
  std::vector<std::string> loaded;
  const auto load = [&](const std::string& path, const char* deployment) {
    loaded.push_back(std::string(deployment) + ": " + path);
    return TriStereoNet{nullptr};
  };
  const DeploymentNetworks bundled = deployment_networks("", "", load);
  ASSERT_TRUE(bundled.pair && bundled.l_shaped);
  EXPECT_TRUE(loaded.empty());  // nothing read before a sample needs it
  bundled.pair();
  bundled.pair();
  bundled.l_shaped();
  EXPECT_EQ(loaded, (std::vector<std::string>{"stereo pairs: " + pair_weights_for("", ""),
                                              "L-shaped rigs: " + l_shaped_weights_for("")}));
  EXPECT_FALSE(pair_weights_for("", "").empty());

  const DeploymentNetworks own = deployment_networks("mine.pt", "", load);
  EXPECT_FALSE(own.pair || own.l_shaped);
  loaded.clear();
  const DeploymentNetworks named = deployment_networks("mine.pt", "pairs.pt", load);
  ASSERT_TRUE(named.pair);
  EXPECT_FALSE(named.l_shaped);
  named.pair();
  EXPECT_EQ(loaded, (std::vector<std::string>{"stereo pairs: pairs.pt"}));
}

}  // namespace
}  // namespace tristereo
