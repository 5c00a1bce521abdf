#include "app/command_line.h"

#include <spdlog/spdlog.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "app/option_checks.h"
#include "core/error.h"
#include "core/output_target.h"
#include "core/threads.h"

namespace tristereo::app {

CommandLine::CommandLine()
    : app("tristereo: dense disparity, depth and 3D points from a trinocular multi-baseline rig "
          "(TriStereoNet)") {
  app.require_subcommand(1);
  app.add_option("--threads", global.threads, "CPU threads (default: all cores)")
      ->check(between(1, kMaxThreads));
  app.add_flag("-v,--verbose", global.verbose, "more output");
}

std::optional<int> parse_command_line(CommandLine& line, int argc, char** argv) {
  CLI::App& app = line.app;
  decimal_numbers_only(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // A misspelt command reaches CLI11 as a stray argument ("A subcommand is required"): say
    // which word was not a command, and what the commands are.
    if (dynamic_cast<const CLI::RequiredError*>(&e) != nullptr && app.get_subcommands().empty()) {
      for (const std::string& word : app.remaining()) {
        if (word.empty() || word[0] == '-') continue;
        std::string names;
        for (const CLI::App* c : app.get_subcommands({})) {
          names += (names.empty() ? "" : ", ") + c->get_name();
        }
        std::cerr << "unknown command '" << word << "': the commands are " << names
                  << " (tristereo --help)\n";
        return 2;
      }
    }
    return app.exit(e);
  }
  spdlog::set_pattern(kLogPattern);
  spdlog::set_level(line.global.verbose ? spdlog::level::debug : spdlog::level::info);
  set_tool_threads(line.global.threads);
  return std::nullopt;
}

int run_command(const std::function<void()>& run) {
  try {
    const InputScope run_inputs;  // what the command reads, no output of it may replace
    run();
  } catch (const std::exception& e) {  // Error, std::filesystem, OpenCV, allocation: one line
    spdlog::error("{}", e.what());
    return 1;
  }
  return 0;
}

void exit_now(int status) {
  spdlog::shutdown();
  std::cout.flush();
  std::cerr.flush();
  std::fflush(nullptr);
  std::_Exit(status);
}

}  // namespace tristereo::app
