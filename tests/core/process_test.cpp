#include "core/process.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "test_util.h"

namespace tristereo {
namespace {

// What a shell would run ($(...), backquotes, quotes that end a quoted string) reaches the
// program as the argument it is.
TEST(Process, ArgumentsReachTheProgramAsTheyAreWithoutAShell) {
  testing::TempDir dir;
  const std::string hostile = "it's $(touch " + dir.file("pwned") + ") `touch " +
                              dir.file("pwned2") + "`; touch " + dir.file("pwned3");
  const std::string log = dir.file("it's a log.txt");
  EXPECT_EQ(run_process({"printf", "%s|%s", hostile, "two words"}, {log, ""}), 0);
  EXPECT_EQ(testing::read_text(log), hostile + "|two words");
  for (const char* f : {"pwned", "pwned2", "pwned3"}) {
    EXPECT_FALSE(std::filesystem::exists(dir.file(f))) << f;
  }
  std::string out;
  EXPECT_EQ(run_process_capture({"printf", "%s", hostile}, out), 0);
  EXPECT_EQ(out, hostile);
}

TEST(Process, ExitStatusWorkingFolderAndMissingPrograms) {
  testing::TempDir dir;
  EXPECT_EQ(run_process({"sh", "-c", "exit 3"}), 3);
  EXPECT_EQ(run_process({"touch", "here"}, {"", dir.path().string()}), 0);
  EXPECT_TRUE(std::filesystem::exists(dir.file("here")));
  EXPECT_EQ(run_process({"no-such-program-tristereo"}), -1);
  std::string out;
  EXPECT_EQ(run_process_capture({"no-such-program-tristereo"}, out), -1);
  EXPECT_TRUE(program_on_path("sh"));
  EXPECT_FALSE(program_on_path("no-such-program-tristereo"));
}

TEST(Process, AChildAnswersLineByLineAndItsEndIsSeen) {
  // `sed` answers each line as it comes (-u: unbuffered), as infer --stdin does.
  ChildProcess child({"sed", "-u", "s/^/echo: /"});
  for (const std::string line : {"one", "it's $(two)", ""}) {
    child.write_line(line);
    EXPECT_EQ(child.read_line(), "echo: " + line);
  }
  EXPECT_EQ(child.wait(), 0);
  EXPECT_EQ(child.read_line(), std::nullopt);
  EXPECT_EQ(child.wait(), 0);

  ChildProcess done({"sh", "-c", "echo last; exit 4"});
  EXPECT_EQ(done.read_line(), "last");
  EXPECT_EQ(done.read_line(), std::nullopt);
  // Its input is gone once it has exited: an error here, not a SIGPIPE that ends the tests.
  while (true) {
    try {
      done.write_line("more");
    } catch (const Error&) {
      break;
    }
  }
  EXPECT_EQ(done.wait(), 4);
  EXPECT_THROW(ChildProcess({"no-such-program-tristereo"}), Error);
}

}  // namespace
}  // namespace tristereo
