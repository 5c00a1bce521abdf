// The `tristereo` executable: the classical front end (app/hand_over.h). `infer` with a classical
// method runs here, without LibTorch; every other command line goes to the full tool.

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <set>
#include <vector>

#include "app/command_line.h"
#include "app/hand_over.h"
#include "core/allocator.h"
#include "core/error.h"

namespace tristereo::app {

namespace {

std::vector<char*> g_argv;  // the command line, as main received it

// Whether the front end can parse this command line: its command is infer (after the global
// options). --help, --version and the other commands belong to the full tool.
bool front_command(int argc, char** argv) {
  const std::set<std::string> flags = {"-v", "--verbose"};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (flags.count(a) > 0 || a.rfind("--threads=", 0) == 0) continue;
    if (a == "--threads") {
      ++i;
      continue;
    }
    return a == "infer";
  }
  return false;
}

}  // namespace

void keep_command_line(int argc, char** argv) { g_argv.assign(argv, argv + argc + 1); }

void hand_over_to_full_tool(const std::string& why) {
  namespace fs = std::filesystem;
  const fs::path full = fs::read_symlink("/proc/self/exe").parent_path() / "tristereo-full";
  spdlog::debug("{}: handing the command line to {}", why, full.string());
  std::cout.flush();
  std::cerr.flush();
  spdlog::default_logger()->flush();
  execv(full.c_str(), g_argv.data());  // returns only where it failed
  throw Error(fmt::format("{} needs the full tool, but {} cannot be run: {}", why, full.string(),
                          std::strerror(errno)));
}

}  // namespace tristereo::app

int main(int argc, char** argv) {
  using namespace tristereo;
  app::keep_command_line(argc, argv);
  // Huge pages (core/allocator.h): glibc reads its tunables only at start-up, so the full tool
  // inherits them and this process starts again with them (where that fails, it goes on without).
  const bool restart = ask_for_huge_pages();
  if (!app::front_command(argc, argv)) {
    return app::run_command([] { app::hand_over_to_full_tool("this command"); });
  }
  if (restart) execv("/proc/self/exe", argv);
  keep_freed_memory_for_reuse();
  app::CommandLine line;
  app::add_infer_command(line.app, line.run);
  if (const std::optional<int> status = app::parse_command_line(line, argc, argv)) return *status;
  return app::run_command(line.run);
}
