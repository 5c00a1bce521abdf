#include "infer/method_options.h"

#include "classical/weighted_median.h"
#include "core/error.h"
#include "infer/cost_network_file.h"

namespace tristereo {
namespace {

// A tri-sgm number in [lo, hi]; `zero_too`: 0 (off) as well, below lo; `odd`: only odd ones (a
// window's side) besides 0.
template <class T>
MethodOption number(std::string name, T TriSgmOptions::*field, double lo, double hi,
                    std::string help, bool zero_too = false, bool odd = false) {
  return number_setting<MethodSettings>(
      std::move(name), [field](auto& m) -> auto& { return m.tri_sgm.*field; },
      NumberBounds{lo, hi, zero_too, odd}, std::move(help));
}

MethodOption choice(std::string name, const std::vector<std::string>& names, std::string help,
                    bool per_run, std::function<void(MethodSettings&, const std::string&)> store,
                    std::function<std::string(const MethodSettings&)> text) {
  return choice_setting<MethodSettings>(std::move(name), names, std::move(help), per_run,
                                        std::move(store), std::move(text));
}

std::vector<MethodOption> make_rows() {
  std::vector<MethodOption> rows;
  rows.push_back(choice(
      "views", {"both", "wide", "narrow"},
      "tri-sgm: both pairs of a triple (trinocular), the wide (L-R) or the narrow (L-M) pair alone",
      true,
      [](MethodSettings& m, const std::string& v) { m.tri_sgm.views = parse_tri_sgm_views(v); },
      [](const MethodSettings& m) { return tri_sgm_views_name(m.tri_sgm.views); }));
  const std::string on_off = "true or false";
  rows.push_back(
      {"fill", OptionType::kSwitch, on_off,
       "tri-sgm: fill holes along rows by the background, the farther of their two neighbours (on "
       "by default; off: 0 = unknown; the confidence is 0 at the filled pixels either way)",
       true,
       [on_off](MethodSettings& m, const std::string& text, const std::string& shown) {
         if (text != "true" && text != "false" && text != "1" && text != "0") {
           refuse_setting(shown, on_off, "'" + text + "'");
         }
         m.tri_sgm.fill = text == "true" || text == "1";
       },
       [](const MethodSettings& m) { return std::string(switch_text(m.tri_sgm.fill)); }});
  rows.push_back(choice(
      "sgbm_pair", {"narrow", "wide"},
      "sgbm: the narrow pair (L-M, its disparity times the ratio) or the wide one (L-R); a stereo "
      "pair always uses its one pair",
      true, [](MethodSettings& m, const std::string& v) { m.sgbm_pair = parse_sgbm_pair(v); },
      [](const MethodSettings& m) { return sgbm_pair_name(m.sgbm_pair); }));
  rows.push_back(choice(
      "cost", {"census", "learned"},
      "tri-sgm: each pair's matching cost: learned (the similarity of a small network's features "
      "of both views, trained on patches of the Middlebury multi-view sets, beside the census "
      "distance: it won under cross-validation, docs/tri_sgm.md) or census (9x7 census distances "
      "alone)",
      false,
      [](MethodSettings& m, const std::string& v) { m.tri_sgm.cost = parse_tri_sgm_cost(v); },
      [](const MethodSettings& m) { return tri_sgm_cost_name(m.tri_sgm.cost); }));
  rows.push_back(file_setting<MethodSettings>(
      "cost_model", "bundled or a file",
      "tri-sgm: the learned cost's network: bundled (data/weights/cost_network.json) or a file "
      "of scripts/train_matching_cost.py",
      [](MethodSettings& m, const std::string& v) {
        m.cost_model = v;
        m.tri_sgm.cost_network = nullptr;  // read from cost_model when the method is made
      },
      [](const MethodSettings& m) { return m.cost_model; }));
  rows.push_back(number("learned_scale", &TriSgmOptions::learned_scale, 0.001, 1000,
                        "tri-sgm, where both pairs of a triple are matched: the learned pair "
                        "cost is this times (1 - similarity), at most 63 (the census distances' "
                        "scale)"));
  rows.push_back(number("census_weight", &TriSgmOptions::census_weight, 0, 16,
                        "tri-sgm, where both pairs of a triple are matched: the census distance "
                        "times this is added to the learned cost (0: the learned cost alone)"));
  rows.push_back(number("pair_learned_scale", &TriSgmOptions::pair_learned_scale, 0.001, 1000,
                        "tri-sgm: the learned scale where one pair is matched (a stereo pair, "
                        "or the views wide or narrow)"));
  rows.push_back(number("pair_census_weight", &TriSgmOptions::pair_census_weight, 0, 16,
                        "tri-sgm: the census weight where one pair is matched"));
  rows.push_back(number("tri_sgm_p1", &TriSgmOptions::p1, 0, 2000,
                        "tri-sgm: penalty of a 1 px disparity step"));
  rows.push_back(number("tri_sgm_p2", &TriSgmOptions::p2, 0, 2000,
                        "tri-sgm: penalty of a larger step (less across edges; at least P1)"));
  rows.push_back(number("intensity_weight", &TriSgmOptions::intensity_weight, 0, 16,
                        "tri-sgm: weight of the intensity (Birchfield-Tomasi) term beside "
                        "census; 0: census alone (robust to exposure differences between the "
                        "cameras)"));
  rows.push_back(number("intensity_cap", &TriSgmOptions::intensity_cap, 1, 255,
                        "tri-sgm: grey levels at which the intensity term is truncated"));
  rows.push_back(number("gradient_weight", &TriSgmOptions::gradient_weight, 0, 16,
                        "tri-sgm: weight of the same term on the horizontal gradient (Sobel, "
                        "clipped to +-63); 0: off"));
  rows.push_back(number("gradient_cap", &TriSgmOptions::gradient_cap, 1, 255,
                        "tri-sgm: gradient levels at which the gradient term is truncated"));
  rows.push_back(number("tri_sgm_median", &TriSgmOptions::median, 3, 15,
                        "tri-sgm: side of the median filter of the disparities (before the "
                        "speckle filter): odd, 3..15 weighted, 3 or 5 plain (a median sigma of "
                        "0); 0: off",
                        true, true));
  rows.push_back(number("tri_sgm_median_sigma", &TriSgmOptions::median_sigma,
                        WeightedMedianOptions::kMinSigma, WeightedMedianOptions::kMaxSigma,
                        "tri-sgm: grey difference at which a neighbour's weight in that median "
                        "falls to e^-1/2 (the median moves depth edges to the Left image's "
                        "edges); 0: a plain median",
                        true));
  rows.push_back(number("tri_sgm_median_span", &TriSgmOptions::median_span, 0, 1024,
                        "tri-sgm: the weighted median only where a window's disparities span "
                        "more than this (px: depth edges, outliers), the plain 3x3 median "
                        "elsewhere; 0: weighted everywhere"));
  return rows;
}

}  // namespace

const std::vector<MethodOption>& method_options() {
  static const std::vector<MethodOption> rows = make_rows();
  return rows;
}

MethodSettings front_end_method_settings() {
  MethodSettings m;
  m.tri_sgm.cost = parse_tri_sgm_cost(kDefaultTriSgmCost);
  m.tri_sgm.fill = true;
  return m;
}

}  // namespace tristereo
