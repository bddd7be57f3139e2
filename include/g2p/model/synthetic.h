#pragma once
/// A tiny synthetic window set with a mapping from pixels to deltas that a network can learn:
/// in a "left" window a bright blob sits in the left half of every RGB frame (drifting a little
/// from frame to frame) and the future deltas veer left (+y); in a "right" window the blob is on
/// the right and the deltas veer right. tau is random and shifts the forward component a little,
/// so tau matters too; grids hold random obstacles. For tests, the bench and `train --synthetic`.

#include <cstdint>

#include "g2p/data/window.h"

namespace g2p::model {

/// `count` windows of `shape`, alternating left/right, fully determined by `seed`.
data::InMemoryWindows MakeSyntheticWindows(const data::WindowShape& shape, int count,
                                           uint64_t seed);

/// The deltas of a synthetic window: side +1 (left) / -1 (right); MakeSyntheticWindows passes
/// u = tau_x - 3 (tau_x in [0.5, 6] m). delta_i = (0.05 + 0.01 * clamp(u, -1, 1), side * 0.03) m.
inline void SyntheticDeltas(int side, float u, int l, float* out) {
  const float t = u < -1.f ? -1.f : (u > 1.f ? 1.f : u);
  for (int i = 0; i < l; ++i) {
    out[2 * i] = 0.05f + 0.01f * t;
    out[2 * i + 1] = 0.03f * float(side);
  }
}

}  // namespace g2p::model
