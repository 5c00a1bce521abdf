#include "core/file_util.h"

#include <gtest/gtest.h>

#include <iterator>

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

}  // namespace
}  // namespace tristereo
