#include "core/output_target.h"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/un.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/file_util.h"
#include "test_util.h"

namespace tristereo {
namespace {

namespace fs = std::filesystem;

std::string text_of(const std::string& path) {
  const std::vector<uint8_t> bytes = read_file_bytes(path);
  return std::string(bytes.begin(), bytes.end());
}

// The write refused with an error naming the target and `words`; what was there is kept.
void expect_refused(const std::string& path, const std::string& words) {
  const fs::file_status before = fs::symlink_status(path);
  try {
    write_file_atomically(path, std::string("output"));
    FAIL() << "expected " << path << " to be refused";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(words), std::string::npos) << what;
  }
  EXPECT_EQ(fs::symlink_status(path).type(), before.type());
  for (const auto& entry : fs::directory_iterator(fs::path(path).parent_path())) {
    EXPECT_EQ(entry.path().string().find(".tmp"), std::string::npos) << entry.path();
  }
}

TEST(OutputTarget, AFifoASocketAFolderAndADeviceAreNeverReplaced) {
  testing::TempDir dir;
  ASSERT_EQ(::mkfifo(dir.file("fifo").c_str(), 0644), 0);
  expect_refused(dir.file("fifo"), "a FIFO");
  fs::create_directories(dir.file("folder"));
  expect_refused(dir.file("folder"), "a folder");
  const int s = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  const std::string socket_path = dir.file("socket");
  ASSERT_LT(socket_path.size(), sizeof(address.sun_path));
  socket_path.copy(address.sun_path, socket_path.size());
  ASSERT_EQ(::bind(s, reinterpret_cast<sockaddr*>(&address), sizeof(address)), 0);
  expect_refused(socket_path, "a socket");
  ::close(s);
  // A link to a FIFO is refused as the FIFO is: the link is written through, never replaced.
  fs::create_symlink(dir.file("fifo"), dir.file("link_to_fifo"));
  expect_refused(dir.file("link_to_fifo"), "a FIFO");
  // The null device's numbers, made here (never the real /dev): only root may make one.
  if (::mknod(dir.file("null").c_str(), S_IFCHR | 0666, makedev(1, 3)) != 0) {
    GTEST_SKIP() << "mknod needs root; the character device case is not run";
  }
  expect_refused(dir.file("null"), "a character device");
}

TEST(OutputTarget, ALinkIsWrittenThroughAndStaysALink) {
  testing::TempDir dir;
  write_file_atomically(dir.file("file.txt"), std::string("before"));
  fs::create_symlink("file.txt", dir.file("link.txt"));
  write_file_atomically(dir.file("link.txt"), std::string("after"));
  EXPECT_TRUE(fs::is_symlink(dir.file("link.txt")));
  EXPECT_EQ(text_of(dir.file("file.txt")), "after");
}

TEST(OutputTarget, ARunsInputIsRefusedUnderAnyOfItsNames) {
  testing::TempDir dir;
  write_file_atomically(dir.file("input.bag"), std::string("drive"));
  fs::create_symlink(dir.file("input.bag"), dir.file("link.bag"));
  fs::create_hard_link(dir.file("input.bag"), dir.file("hard.bag"));
  {
    const InputScope run;
    text_of(dir.file("input.bag"));  // read: noted as an input
    expect_refused(dir.file("input.bag"), "one of this run's inputs");
    expect_refused(dir.file("link.bag"), "one of this run's inputs");
    expect_refused(dir.file("hard.bag"), "one of this run's inputs");
    EXPECT_FALSE(removable_output(dir.file("input.bag")));
    write_file_atomically(dir.file("other.bag"), std::string("output"));  // not an input
    EXPECT_TRUE(removable_output(dir.file("other.bag")));
    release_input(dir.file("link.bag"));  // the run's own to replace after all (a checkpoint)
    write_file_atomically(dir.file("input.bag"), std::string("drive"));
  }
  EXPECT_EQ(text_of(dir.file("input.bag")), "drive");
  // Without a run (a library's caller), nothing read is an input.
  write_file_atomically(dir.file("input.bag"), std::string("rewritten"));
  EXPECT_EQ(text_of(dir.file("input.bag")), "rewritten");
}

}  // namespace
}  // namespace tristereo
