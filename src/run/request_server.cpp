#include "run/request_server.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <memory>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "data/datasets.h"
#include "data/frame_requests.h"

namespace tristereo {

FrameSource request_source(std::istream& in, const std::string& name) {
  auto line = std::make_shared<int64_t>(0), index = std::make_shared<int64_t>(0);
  auto ids = std::make_shared<RequestIds>();
  return [&in, name, line, index, ids]() -> std::optional<StreamFrame> {
    bool too_long = false;
    while (const std::optional<std::string> text =
               read_request_line(in, kMaxRequestBytes, &too_long)) {
      StreamFrame f;
      f.line = ++*line;
      f.sample.id = fmt::format("{:06d}", *index);
      try {
        if (too_long) {
          throw Error(
              fmt::format("{}:{}: a line of more than {} bytes", name, *line, kMaxRequestBytes));
        }
        const std::optional<FrameRequest> r = parse_frame_request(*text, name, *line, *index);
        if (!r) continue;
        f.sample.id = r->id;
        f.sample = r->top.empty() ? read_views(r->id, r->left, r->middle, r->right)
                                  : read_l_shaped_views(r->id, r->left, r->top, r->right);
        ids->claim(r->id, fmt::format("{}:{}", name, *line), *line);
      } catch (const std::exception& e) {
        f.error = e.what();
      }
      ++*index;
      return f;
    }
    return std::nullopt;
  };
}

namespace {

// One request's reply, once its files are written (or with its error).
void reply(const Prediction& p, const DisparityMethod& method, const RigGeometry* rig,
           const RunOptions& options, std::ostream& out) {
  nlohmann::ordered_json j = {{"line", p.line}, {"id", p.sample.id}};
  std::string error = p.error;
  if (error.empty()) {
    into_error(true, error, [&] {
      j["files"] = write_outputs(p, method, rig, options);
      j["out"] = p.dir;
      j["seconds"] = p.seconds;
    });
  }
  if (!error.empty()) j = {{"line", p.line}, {"id", p.sample.id}, {"error", error}};
  // Bytes that are not UTF-8 (a path's, quoted in an error) replaced: a reply is always JSON.
  out << j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)
      << std::endl;  // flushed: the requester waits for it
}

}  // namespace

void serve_requests(DisparityMethod& method, std::istream& in, std::ostream& out,
                    const Rectifier* rectifier, const RigGeometry* rig, const RunOptions& options) {
  spdlog::info(
      "infer --stdin: {} serving requests, one frame a line (LEFT [MIDDLE] RIGHT or a "
      "JSON object); replies on standard output",
      method.label());
  const StreamStats stats = run_stream(
      method, request_source(in, "stdin"), -1, rectifier, rig, options,
      [&](const Prediction& p) { reply(p, method, rig, options, out); }, true);
  report_stream(stats, method, options);
  if (stats.failed > 0) {
    throw Error(fmt::format("infer --stdin: {} of {} requests failed (their replies say why)",
                            stats.failed, stats.failed + stats.frames));
  }
}

}  // namespace tristereo
