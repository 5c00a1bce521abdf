#include "infer/cost_network_file.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/error.h"

namespace tristereo {
namespace {

// A two-layer network file: 1 -> 2 -> 3 channels.
nlohmann::json network_json() {
  const auto weight = [](int outputs, int inputs) {
    nlohmann::json w = nlohmann::json::array();
    for (int o = 0; o < outputs; ++o) w.push_back(std::vector<double>(inputs * 9, 0.1 * (o + 1)));
    return w;
  };
  return {{"format", "tristereo-cost-network"},
          {"version", 1},
          {"kernel", 3},
          {"input", "standardised grey"},
          {"training", {{"steps", 1}}},
          {"layers",
           {{{"weight", weight(2, 1)}, {"bias", {0.0, 0.5}}},
            {{"weight", weight(3, 2)}, {"bias", {0.0, 0.0, 1.0}}}}}};
}

void expect_refused(const nlohmann::json& j, const std::string& words) {
  try {
    parse_cost_network(j.dump(), "cost.json");
    FAIL() << "accepted; expected: " << words;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cost.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

TEST(CostNetworkFile, AFileIsCheckedFieldByField) {
  const CostNetwork n = parse_cost_network(network_json().dump(), "cost.json");
  ASSERT_EQ(n.layers.size(), 2u);
  EXPECT_EQ(n.channels(), 3);
  EXPECT_EQ(n.layers[1].inputs(), 2);
  EXPECT_FLOAT_EQ(n.layers[1].weight.at<float>(2, 17), 0.3f);
  EXPECT_FLOAT_EQ(n.layers[0].bias.at<float>(0, 1), 0.5f);

  nlohmann::json j = network_json();
  j["extra"] = 1;
  expect_refused(j, "unknown cost network field 'extra'");
  j = network_json();
  j["version"] = 2;
  expect_refused(j, "not a cost network");
  j = network_json();
  j["format"] = 1;  // a number, where value() threw nlohmann's type_error
  expect_refused(j, "not a cost network");
  j = network_json();
  j["kernel"] = 5;
  expect_refused(j, "'kernel' must be 3");
  j = network_json();
  j["input"] = "rgb";
  expect_refused(j, "'input'");
  j = network_json();
  j["layers"][1]["weight"][0][4] = "x";
  expect_refused(j, "layer 1 weight: entry [0][4] is not a number");
  j = network_json();
  j["layers"][1]["bias"] = {0.0, 1.0};
  expect_refused(j, "layer 1: the bias must have one entry per output");
  j = network_json();
  j["layers"].erase(0);  // the first layer now takes two inputs
  expect_refused(j, "layer 0: takes 2 inputs");
  j = network_json();
  j["layers"] = nlohmann::json::array();
  expect_refused(j, "'layers' must be an array of 1 to 16");
  EXPECT_THROW(parse_cost_network("{", "cost.json"), Error);
  EXPECT_THROW(read_cost_network("/nonexistent/cost.json"), Error);
}

TEST(CostNetworkFile, TheBundledNetworkReads) {
  const std::shared_ptr<const CostNetwork> n = named_cost_network("bundled");
  ASSERT_TRUE(n);
  EXPECT_GT(n->channels(), 0);
}

}  // namespace
}  // namespace tristereo
