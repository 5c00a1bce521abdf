#pragma once

// A rig's recorded videos as a stream of samples: one video file per camera (any container and
// codec OpenCV's videoio decodes), frame k of each making sample k. Read in order, as `infer`'s
// stream reads; another order seeks.

#include <memory>
#include <string>
#include <vector>

#include "data/datasets.h"

namespace tristereo {

// `videos`: Left, Middle, Right (an L-shaped rig's `layout`: Left, Top, Right), or Left, Right for
// a stereo pair. Throws Error naming the file that cannot be opened or holds no frames; videos of
// different lengths run to the shortest (`frame_counts` says what each holds).
std::unique_ptr<Dataset> make_video_dataset(const std::vector<std::string>& videos,
                                            RigLayout layout = RigLayout::kInline,
                                            std::vector<int64_t>* frame_counts = nullptr);

}  // namespace tristereo
