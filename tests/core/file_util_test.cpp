#include "core/file_util.h"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <functional>
#include <iterator>
#include <thread>

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "test_util.h"

namespace tristereo {
namespace {

TEST(FileUtil, GlobListsMatchesSortedAndNamesAPatternWithoutAny) {
  testing::TempDir dir;
  for (const char* f : {"left_10.png", "left_02.png", "right_01.png"}) {
    std::ofstream(dir.file(f)) << "x";
  }
  EXPECT_EQ(glob_files(dir.file("left_*.png")),
            (std::vector<std::string>{dir.file("left_02.png"), dir.file("left_10.png")}));
  try {
    glob_files(dir.file("middle_*.png"));
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("middle_*.png"), std::string::npos) << e.what();
  }
}

TEST(FileUtil, AtomicWriteReplacesTheFileAndLeavesNoTemporary) {
  testing::TempDir dir;
  write_file_atomically(dir.file("a.txt"), std::string("first"));
  write_file_atomically(dir.file("a.txt"), std::string("second"));
  const std::vector<uint8_t> bytes = read_file_bytes(dir.file("a.txt"));
  EXPECT_EQ(std::string(bytes.begin(), bytes.end()), "second");
  // No temporary beside it: the folder holds the file alone.
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()),
                          std::filesystem::directory_iterator{}),
            1);
}

TEST(FileUtil, AScratchFolderIsItsOwnAndGoesWithWhatItHolds) {
  std::string path;
  {
    const ScratchDir a("tristereo_test_"), b("tristereo_test_");
    path = a.path;
    EXPECT_NE(a.path, b.path);
    EXPECT_TRUE(std::filesystem::is_directory(a.path));
    std::filesystem::create_directories(a.path + "/deeper");
    write_file_atomically(a.path + "/deeper/file.txt", std::string("x"));
  }
  EXPECT_FALSE(std::filesystem::exists(path));
}

// What a user names as a text file: a regular file of bounded size; a FIFO (which would wait for a
// writer) or a device (which has no end) is refused at once, a pipe only where asked for.
TEST(FileUtil, ATextFileIsRegularAndBoundedAndAPipeOnlyWhereAskedFor) {
  testing::TempDir dir;
  std::ofstream(dir.file("rig.json")) << "{}";
  EXPECT_EQ(read_text_file(dir.file("rig.json"), "a rig description", 16), "{}");
  std::ofstream(dir.file("big.json")) << std::string(100, ' ');
  auto error_of = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of([&] {
              read_text_file(dir.file("big.json"), "a rig description", 64);
            }).find("a rig description of more than"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              read_text_file("/dev/zero", "a rig description", 1 << 20);
            }).find("/dev/zero: a character device, not a rig description"),
            std::string::npos);
  ASSERT_EQ(::mkfifo(dir.file("fifo").c_str(), 0644), 0);
  EXPECT_NE(error_of([&] {
              read_text_file(dir.file("fifo"), "a rig description", 1 << 20);
            }).find("a FIFO, not a rig description"),
            std::string::npos);
  EXPECT_NE(error_of([&] { read_file_bytes(dir.file("fifo")); }).find("a FIFO, not a regular"),
            std::string::npos);
  // A list down a FIFO, from another thread's writer.
  std::thread writer([&] { std::ofstream(dir.file("fifo")) << "a b c\n"; });
  EXPECT_EQ(read_text_file(dir.file("fifo"), "a list file", 1 << 20, /*pipe_ok=*/true), "a b c\n");
  writer.join();
}

}  // namespace
}  // namespace tristereo
