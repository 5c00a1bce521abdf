// `tristereo profile`: parameters and multiply-accumulates of the inference graph.

#include <fmt/format.h>

#include <iostream>
#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "model/profile.h"
#include "model/tristereo_net.h"

namespace tristereo::app {

namespace {

struct ProfileOptions {
  NetworkOptions network;
  int64_t height = 256;
  int64_t width = 512;
  bool json = false;
};

nlohmann::ordered_json tally_json(const MacTally& t) {
  return {{"macs_thop", t.macs_thop}, {"macs", t.macs}};
}

void run_profile(const ProfileOptions& o) {
  TriStereoNet net = make_network(o.network);
  const NetworkProfile p = profile_network(*net, o.height, o.width);
  const ModelConfig& c = net->config();
  if (o.json) {
    nlohmann::ordered_json j;
    j["input"] = fmt::format("3 x 1x3x{}x{}, maxdisp {}, variant {}, inference", o.height, o.width,
                             c.maxdisp, c.variant);
    j["variant"] = c.variant;
    j["height"] = o.height;
    j["width"] = o.width;
    j["maxdisp"] = c.maxdisp;
    j["params"] = p.params;
    j["macs_thop"] = p.layers.macs_thop;
    j["macs"] = p.layers.macs;
    j["macs_thop_with_operations"] = p.all.macs_thop;
    j["macs_with_operations"] = p.all.macs;
    nlohmann::ordered_json modules = nlohmann::ordered_json::object();
    for (const auto& m : p.modules) {
      nlohmann::ordered_json e = tally_json(m.macs);
      e["params"] = m.params;
      modules[m.name] = e;
    }
    j["per_module"] = modules;
    nlohmann::ordered_json ops = nlohmann::ordered_json::object();
    for (const auto& [name, t] : p.operations) ops[name] = tally_json(t);
    j["operations"] = ops;
    j["note"] =
        "macs_thop: profiler convention (transposed conv per output element, batch norm 2 per "
        "element), layers only; macs: true work (transposed conv per input element, batch norm "
        "not counted). operations (correlation, spline alignment, soft-argmin) are listed "
        "apart; upsampling and softmax are not counted.";
    std::cout << j.dump(1) << "\n";
    return;
  }
  std::cout << fmt::format("TriStereoNet {} at {}x{}, maxdisp {} (inference graph, batch 1)\n",
                           c.variant, o.height, o.width, c.maxdisp);
  std::cout << fmt::format("{:<20} {:>12} {:>16} {:>16}\n", "module", "params", "GMAC (thop)",
                           "GMAC (true)");
  for (const auto& m : p.modules) {
    std::cout << fmt::format("{:<20} {:>12} {:>16.3f} {:>16.3f}\n", m.name, m.params,
                             m.macs.macs_thop * 1e-9, m.macs.macs * 1e-9);
  }
  for (const auto& [name, t] : p.operations) {
    std::cout << fmt::format("{:<20} {:>12} {:>16.3f} {:>16.3f}\n", name, "-", t.macs_thop * 1e-9,
                             t.macs * 1e-9);
  }
  std::cout << fmt::format("{:<20} {:>12} {:>16.3f} {:>16.3f}\n", "total (layers)", p.params,
                           p.layers.macs_thop * 1e-9, p.layers.macs * 1e-9);
  std::cout << fmt::format("{:<20} {:>12} {:>16.3f} {:>16.3f}\n", "total (with ops)", "",
                           p.all.macs_thop * 1e-9, p.all.macs * 1e-9);
}

}  // namespace

void add_profile_command(CLI::App& app, std::function<void()>& run) {
  auto options = std::make_shared<ProfileOptions>();
  CLI::App* cmd = app.add_subcommand(
      "profile", "count parameters and multiply-accumulates of the inference graph");
  options->network.add_to(*cmd, /*weights_required=*/false);
  cmd->add_option("--height", options->height, "input height (multiple of 16)")
      ->capture_default_str();
  cmd->add_option("--width", options->width, "input width (multiple of 16)")->capture_default_str();
  cmd->add_flag("--json", options->json, "print a JSON object");
  cmd->callback([options, &run] { run = [options] { run_profile(*options); }; });
}

}  // namespace tristereo::app
