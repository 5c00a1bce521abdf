#include "infer/bundled_data.h"

#include <dlfcn.h>

#include <filesystem>
#include <vector>

#include "core/error.h"

namespace tristereo {

namespace fs = std::filesystem;

std::string data_root() {
  // The running executable (<prefix>/bin/tristereo) and the file holding this code, which is
  // the Python module when that is loaded (<prefix>/lib/python3.X/dist-packages/tristereo*.so).
  std::vector<fs::path> anchors;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) anchors.push_back(exe.parent_path());
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&data_root), &info) != 0 && info.dli_fname) {
    anchors.push_back(fs::absolute(info.dli_fname, ec).parent_path());
  }
  for (fs::path dir : anchors) {
    for (int up = 0; up < 4 && !dir.empty() && dir != dir.root_path(); ++up) {
      dir = dir.parent_path();
      const fs::path installed = dir / "share" / "tristereo";
      if (fs::is_directory(installed / "data" / "weights", ec)) return installed.string();
    }
  }
  return TRISTEREO_SOURCE_DIR;
}

std::string bundled_weights_path() {
  const std::string path = data_root() + "/data/weights/tristereo_real.pt";
  if (!fs::exists(path)) {
    throw Error("no weights given and the bundled weights " + path + " are missing");
  }
  return path;
}

std::string bundled_pair_weights_path() {
  const std::string path = data_root() + "/data/weights/tristereo_real_pair.pt";
  return fs::exists(path) ? path : "";
}

std::string bundled_l_shaped_weights_path() {
  const std::string path = data_root() + "/data/weights/tristereo_l_shaped.pt";
  return fs::exists(path) ? path : "";
}

std::string bundled_veto_model_path() { return data_root() + "/data/weights/veto_triple.json"; }
std::string bundled_pair_veto_model_path() { return data_root() + "/data/weights/veto_pair.json"; }

std::string bundled_cost_network_path() { return data_root() + "/data/weights/cost_network.json"; }

std::string pair_weights_for(const std::string& weights, const std::string& pair_weights) {
  if (pair_weights == "none") return "";
  if (!pair_weights.empty()) return pair_weights;
  return weights.empty() ? bundled_pair_weights_path() : "";
}

std::string l_shaped_weights_for(const std::string& weights) {
  return weights.empty() ? bundled_l_shaped_weights_path() : "";
}

}  // namespace tristereo
