#pragma once

// Where tristereo's bundled data lie, for the command line and the Python module alike.

#include <string>

namespace tristereo {

// Where data/ (bundled weights, demo and sample data), python/ and bench/ lie: <prefix>/share/
// tristereo of an installed tool or module (`cmake --install`; the prefix may be moved), else
// the source tree this binary was built from.
std::string data_root();

// The bundled weights file (data/weights/ of data_root()); throws Error when missing.
std::string bundled_weights_path();

// The bundled weights for stereo pairs alone (data/weights/tristereo_real_pair.pt); "" where
// absent.
std::string bundled_pair_weights_path();

// The bundled weights for L-shaped rigs (data/weights/tristereo_l_shaped.pt); "" where absent.
std::string bundled_l_shaped_weights_path();

// The bundled veto model for triples (data/weights/veto_triple.json, infer/veto_model.h).
std::string bundled_veto_model_path();
// The bundled check of stereo pairs beside the hand veto (data/weights/veto_pair.json).
std::string bundled_pair_veto_model_path();
// The bundled learned matching cost of tri-sgm (data/weights/cost_network.json,
// classical/cost_network.h).
std::string bundled_cost_network_path();

// The weights that run stereo pairs ("": the main weights): `pair_weights` as named ("none": the
// main weights); unnamed, the bundled pair weights where no main `weights` were named, since
// weights a user names (fine-tuned on a rig) serve both deployments.
std::string pair_weights_for(const std::string& weights, const std::string& pair_weights);
// The weights that run L-shaped rigs ("": the main weights): the bundled L-shaped weights where no
// main `weights` were named (weights a user names serve every rig).
std::string l_shaped_weights_for(const std::string& weights);

}  // namespace tristereo
