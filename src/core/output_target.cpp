#include "core/output_target.h"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <deque>
#include <filesystem>
#include <mutex>
#include <optional>
#include <set>
#include <utility>

#include "core/error.h"
#include "core/file_util.h"

namespace tristereo {

namespace {

using FileId = std::pair<dev_t, ino_t>;

constexpr size_t kKeptInputs = 1024, kRecentInputs = 65536;

struct Inputs {
  std::mutex mutex;
  int runs = 0;  // live InputScopes
  std::set<FileId> kept, recent;
  std::deque<FileId> order;  // of `recent`, oldest first
};

// The file `path` names (links followed); nothing where it does not exist.
std::optional<FileId> file_id(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return std::nullopt;
  return FileId{st.st_dev, st.st_ino};
}

Inputs& inputs() {
  static Inputs i;
  return i;
}

bool is_input(const struct stat& st) {
  Inputs& in = inputs();
  const FileId id{st.st_dev, st.st_ino};
  std::lock_guard<std::mutex> lock(in.mutex);
  return in.kept.count(id) > 0 || in.recent.count(id) > 0;
}

}  // namespace

InputScope::InputScope() {
  Inputs& in = inputs();
  std::lock_guard<std::mutex> lock(in.mutex);
  ++in.runs;
}

InputScope::~InputScope() {
  Inputs& in = inputs();
  std::lock_guard<std::mutex> lock(in.mutex);
  if (--in.runs > 0) return;
  in.kept.clear();
  in.recent.clear();
  in.order.clear();
}

void note_input(const std::string& path) {
  const std::optional<FileId> found = file_id(path);
  if (!found) return;
  const FileId id = *found;
  Inputs& in = inputs();
  std::lock_guard<std::mutex> lock(in.mutex);
  if (in.runs == 0) return;
  if (in.kept.count(id) > 0 || in.recent.count(id) > 0) return;
  if (in.kept.size() < kKeptInputs) {
    in.kept.insert(id);
    return;
  }
  in.recent.insert(id);
  in.order.push_back(id);
  if (in.order.size() > kRecentInputs) {
    in.recent.erase(in.order.front());
    in.order.pop_front();
  }
}

void release_input(const std::string& path) {
  const std::optional<FileId> found = file_id(path);
  if (!found) return;
  const FileId id = *found;
  Inputs& in = inputs();
  std::lock_guard<std::mutex> lock(in.mutex);
  in.kept.erase(id);
  if (in.recent.erase(id) > 0) in.order.erase(std::find(in.order.begin(), in.order.end(), id));
}

std::string output_target(const std::string& path) {
  std::error_code ec;
  std::string target = path;
  // Written through a link: the link stays, the file it names is replaced.
  if (std::filesystem::is_symlink(path, ec)) {
    target = std::filesystem::weakly_canonical(path, ec).string();
    if (ec) throw Error(path + ": cannot resolve the link (" + ec.message() + ")");
  }
  struct stat st {};
  if (::stat(target.c_str(), &st) != 0) {
    if (errno == ENOENT) return target;
    throw Error(path + ": cannot write (" + std::strerror(errno) + ")");
  }
  if (!S_ISREG(st.st_mode)) {
    throw Error(path + ": exists and is " + file_type_name(st.st_mode) +
                ", which an output never replaces; give a path to a regular file or a new one");
  }
  if (is_input(st)) {
    throw Error(path + ": is one of this run's inputs" +
                (target != path ? " (through a link, " + target + ")" : std::string()) +
                "; an output never replaces an input: write it elsewhere");
  }
  return target;
}

bool removable_output(const std::string& path) {
  struct stat st {};
  return ::lstat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && !is_input(st);
}

}  // namespace tristereo
