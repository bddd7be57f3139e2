#include "convert.h"

namespace g2p::model::internal {

// cloned for AVX2 so the de-interleave vectorizes where the CPU has it; the avx2 clone has no FMA,
// so a * x + b stays two roundings as in the torch ops
__attribute__((target_clones("avx2", "default"))) void ConvertFrame(const uint8_t* src,
                                                                    size_t pixels, const float* a,
                                                                    const float* b, float* r,
                                                                    float* g, float* bl) {
  const float a0 = a[0], a1 = a[1], a2 = a[2], b0 = b[0], b1 = b[1], b2 = b[2];
  for (size_t p = 0; p < pixels; ++p) {
    r[p] = float(src[3 * p]) * a0 + b0;
    g[p] = float(src[3 * p + 1]) * a1 + b1;
    bl[p] = float(src[3 * p + 2]) * a2 + b2;
  }
}

__attribute__((target_clones("avx2", "default"))) void ConvertGrid(const int8_t* src, size_t cells,
                                                                   float free_v, float occupied_v,
                                                                   float unknown_v, float* out) {
  for (size_t p = 0; p < cells; ++p) {
    const int8_t v = src[p];
    out[p] = v < 0 ? unknown_v : (v >= 50 ? occupied_v : free_v);
  }
}

}  // namespace g2p::model::internal
