#pragma once
// Raw sensor bytes -> the network's normalized float planes (internal to src/model). The
// arithmetic matches the torch ops of the reference normalization bit for bit: one float multiply,
// then one float add (no fused multiply-add), so training and inference see the same values.

#include <cstddef>
#include <cstdint>

namespace g2p::model::internal {

// HWC uint8 pixels -> three planes r, g, b: float(pixel) * a[c] + b[c]
void ConvertFrame(const uint8_t* src, size_t pixels, const float* a, const float* b, float* r,
                  float* g, float* bl);

// int8 occupancy -> float: the values of free (0..49), occupied (>= 50) and unknown (< 0) cells
void ConvertGrid(const int8_t* src, size_t cells, float free_v, float occupied_v, float unknown_v,
                 float* out);

}  // namespace g2p::model::internal
