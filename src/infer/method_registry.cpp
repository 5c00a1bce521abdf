#include "infer/method_registry.h"

#include "core/error.h"

namespace tristereo {

const std::vector<MethodInfo>& method_registry() {
  static const std::vector<MethodInfo> registry = {
      {MethodKind::kNet, "net", "TriStereoNet", false, true, 1.0 / 256, false},
      {MethodKind::kSgbm, "sgbm", "SGBM", true, false, 1.0 / 16, true},
      {MethodKind::kTriSgm, "tri-sgm", "tri-sgm", true, true, 1.0 / 256, true},
  };
  return registry;
}

const MethodInfo& method_info(MethodKind kind) {
  for (const MethodInfo& m : method_registry()) {
    if (m.kind == kind) return m;
  }
  throw Error("a method kind the registry does not hold");  // not reached: every kind is listed
}

std::vector<std::string> method_names() {
  std::vector<std::string> names;
  for (const MethodInfo& m : method_registry()) names.emplace_back(m.name);
  return names;
}

std::string method_names_text(bool classical_only) {
  std::vector<std::string> names;
  for (const MethodInfo& m : method_registry()) {
    if (!classical_only || m.classical) names.emplace_back(m.name);
  }
  std::string text;
  for (size_t i = 0; i < names.size(); ++i) {
    text += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  }
  return text;
}

MethodKind parse_method(const std::string& name, const std::string& what) {
  for (const MethodInfo& m : method_registry()) {
    if (name == m.name) return m.kind;
  }
  throw Error(what + " '" + name + "': expected " + method_names_text());
}

}  // namespace tristereo
