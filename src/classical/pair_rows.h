#pragma once

// tri-sgm's row kernels, shared by the trinocular cost (tri_sgm_cost.cpp) and the multi-view one
// (multi_view.cpp): one pair's costs along a row at a whole shift, in the row-wise (shift-major)
// layout in which every inner loop runs over contiguous x.

#include <cstdint>
#include <vector>

namespace tristereo {

// Birchfield-Tomasi's intervals of a row (twice each value, and the smallest and largest of twice
// its half-pixel interpolants), as arrays that the cost kernel reads contiguously; empty for a
// null row.
struct BtRow {
  std::vector<int16_t> value, lo, hi;
  BtRow(const uint8_t* r, int w);
};

// The Birchfield-Tomasi terms beside census: the grey values' and the horizontal gradient's
// intervals of one view's row (empty where the term is off), and each term's weight (1/16) and cap.
struct RowTerms {
  BtRow intensity, gradient;
};
struct TermWeights {
  int intensity16, intensity_cap, gradient16, gradient_cap;
};

// One pair's row: the reference's and the other view's descriptors on it. Census rows are null
// where census is off; feature rows (channels x width, channel-major) null for the census cost.
struct PairRow {
  const uint64_t *census_ref = nullptr, *census_other = nullptr;
  int census16 = 16;  // census's weight (1/16) beside the learned cost
  const float *features_ref = nullptr, *features_other = nullptr;
  int channels = 0;
  float scale = 0;  // the learned cost's scale
  const RowTerms *terms_ref = nullptr, *terms_other = nullptr;
  TermWeights weights{};
  int width = 0;
};

// out[x] = the pair's cost of reference pixel x against the other view's x - shift (0..63; 1000
// where that leaves the row): the census distance or the learned cost (plus census weighted),
// plus the terms that are on. `scratch`: width floats for the learned cost.
void pair_row_costs(const PairRow& row, int shift, float* scratch, int16_t* out);

// rows (dn x w, d-major) into the volume's row (w x dn, d fastest), in cache-sized blocks.
void transpose_into(const uint8_t* rows, int dn, int w, uint8_t* out);

}  // namespace tristereo
