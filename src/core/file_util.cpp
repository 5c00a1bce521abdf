#include "core/file_util.h"

#include <fcntl.h>
#include <glob.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.h"
#include "core/output_target.h"

namespace tristereo {

std::vector<uint8_t> read_file_bytes(const std::string& path) {
  // Opening a FIFO would wait for a writer, and a device has no end (/dev/zero).
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    throw Error(path + ": " + file_type_name(st.st_mode) + ", not a regular file");
  }
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw Error(path + ": cannot open file");
  note_input(path);
  const std::streamsize size = in.tellg();
  std::vector<uint8_t> bytes(static_cast<size_t>(size > 0 ? size : 0));
  in.seekg(0);
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size)) {
    throw Error(path + ": read failed");
  }
  return bytes;
}

const char* file_type_name(unsigned mode) {
  if (S_ISREG(mode)) return "a regular file";
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

void require_regular_file(const std::string& path, const std::string& what) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    throw Error(path + ": no such " + what +
                (errno == ENOENT ? "" : std::string(" (") + std::strerror(errno) + ")"));
  }
  if (!S_ISREG(st.st_mode)) {
    const bool vowel = std::string("aeiou").find(what.empty() ? 'x' : what[0]) != std::string::npos;
    throw Error(path + ": " + file_type_name(st.st_mode) + ", not " + (vowel ? "an " : "a ") +
                what);
  }
}

std::string read_text_file(const std::string& path, const std::string& what, size_t max_bytes,
                           bool pipe_ok) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw Error(path + ": cannot open " + what);
  if (!S_ISREG(st.st_mode) && !(pipe_ok && S_ISFIFO(st.st_mode))) {
    throw Error(path + ": " + file_type_name(st.st_mode) + ", not " + what);
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open " + what);
  note_input(path);
  std::string text;
  char chunk[65536];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
    text.append(chunk, static_cast<size_t>(in.gcount()));
    if (text.size() > max_bytes) {
      throw Error(path + ": " + what + " of more than " + std::to_string(max_bytes >> 20) + " MiB");
    }
  }
  return text;
}

std::string temporary_path(const std::string& path) {
  // One name per process: two runs writing into one folder do not rename each other's files.
  return path + ".tmp" + std::to_string(::getpid());
}

ScratchDir::ScratchDir(const std::string& prefix) {
  std::string pattern = (std::filesystem::temp_directory_path() / (prefix + "XXXXXX")).string();
  if (!mkdtemp(pattern.data())) {
    throw Error("cannot create a temporary folder " + pattern + ": " + std::strerror(errno));
  }
  path = pattern;
}

ScratchDir::~ScratchDir() {
  std::error_code ec;
  std::filesystem::remove_all(path, ec);
}

namespace {

// The temporary beside `target`, created new (never through a link or over a FIFO left there);
// a regular file left by an interrupted run of this process's id is replaced.
int create_temporary(const std::string& path, const std::string& temp) {
  for (int attempt = 0; attempt < 2; ++attempt) {
    const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd >= 0) return fd;
    struct stat st {};
    if (errno != EEXIST || ::lstat(temp.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) break;
    std::remove(temp.c_str());
  }
  throw Error(path + ": cannot write (cannot create " + temp + ": " + std::strerror(errno) + ")");
}

bool write_all(int fd, const char* data, size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    data += n;
    size -= static_cast<size_t>(n);
  }
  return true;
}

}  // namespace

void write_file_atomically(const std::string& path, const void* data, size_t size) {
  const std::string target = output_target(path);
  const std::string temp = temporary_path(target);
  const int fd = create_temporary(path, temp);
  const bool written = write_all(fd, static_cast<const char*>(data), size);
  const int saved = errno;
  if (::close(fd) != 0 || !written) {
    std::remove(temp.c_str());
    throw Error(path + ": write failed (" + std::strerror(written ? errno : saved) + ")");
  }
  if (std::rename(temp.c_str(), target.c_str()) != 0) {
    std::remove(temp.c_str());
    throw Error(path + ": cannot rename " + temp + " over it");
  }
}

std::vector<std::string> glob_files(const std::string& pattern) {
  glob_t g{};
  const int status = ::glob(pattern.c_str(), 0, nullptr, &g);
  std::vector<std::string> out;
  if (status == 0) out.assign(g.gl_pathv, g.gl_pathv + g.gl_pathc);
  globfree(&g);
  if (out.empty()) throw Error("no files match '" + pattern + "'");
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace tristereo
