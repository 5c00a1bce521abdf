#pragma once

// Every disparity method the tool runs, in one table: the name `--method` (the node's ~method,
// Python's method=) takes, and what the front ends need to know of each method. Code asks the
// table what a method is (classical, with a confidence, its disparities' resolution, what eval
// compares of it), never its name; names are read in one place (parse_method).

#include <string>
#include <vector>

namespace tristereo {

enum class MethodKind { kNet, kSgbm, kTriSgm };

struct MethodInfo {
  MethodKind kind;
  const char* name;   // on the command line: net | sgbm | tri-sgm
  const char* label;  // for people
  // No network: the classical front end runs it without LibTorch, a stream may seed its search
  // (--seed-range), it searches the classical range, takes no weights and no hints.
  bool classical;
  bool has_confidence;  // confidence.pfm; --min-confidence applies
  // Its disparities' step in px (stereo_msgs' delta_d): SGBM's fixed point 1/16; the others
  // float, published at 1/256.
  double resolution;
  // eval compares it on each pair of a triple too (SGBM: wide and narrow; tri-sgm: the triple
  // and each pair), not only as users run it.
  bool eval_per_pair;
};

// In --method's order.
const std::vector<MethodInfo>& method_registry();
const MethodInfo& method_info(MethodKind kind);
inline const char* method_name(MethodKind kind) { return method_info(kind).name; }

// The method `name` names; an Error "WHAT 'NAME': expected net, sgbm or tri-sgm" otherwise.
MethodKind parse_method(const std::string& name, const std::string& what = "--method");
// Every name, in order: {"net", "sgbm", "tri-sgm"}.
std::vector<std::string> method_names();
// The same for people: "net, sgbm or tri-sgm"; the classical ones alone: "sgbm or tri-sgm".
std::string method_names_text(bool classical_only = false);

}  // namespace tristereo
