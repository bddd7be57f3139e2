#include "g2p/model/synthetic.h"

#include <algorithm>
#include <cmath>

#include "g2p/core/error.h"
#include "g2p/core/rng.h"

namespace g2p::model {

data::InMemoryWindows MakeSyntheticWindows(const data::WindowShape& shape, int count,
                                           uint64_t seed) {
  Require(count >= 1, "synthetic dataset needs at least one window, got {}", count);
  Require(shape.k >= 1 && shape.l >= 1 && shape.image_size >= 4 && shape.grid_size >= 4,
          "bad synthetic window shape");
  data::InMemoryWindows windows(shape);
  const int s = shape.image_size, g = shape.grid_size;
  for (int i = 0; i < count; ++i) {
    Rng rng = Rng::Stream(seed, "model.synthetic", uint64_t(i));
    const int side = i % 2 == 0 ? 1 : -1;  // +1 left, -1 right
    data::Window w;
    w.gesture = side > 0 ? "left" : "right";
    w.rgb.resize(size_t(shape.k) * s * s * 3);
    w.occupancy.resize(size_t(shape.k) * g * g);
    // a bright blob in the left (image columns < s/2) or right half, drifting over the frames
    const double radius = std::max(1.5, s / 8.0);
    double cx = side > 0 ? rng.Uniform(radius, s / 2.0 - radius / 2)
                         : rng.Uniform(s / 2.0 + radius / 2, s - radius);
    double cy = rng.Uniform(radius, s - radius);
    const uint8_t base = uint8_t(rng.UniformInt(30, 90));
    for (int t = 0; t < shape.k; ++t) {
      uint8_t* frame = w.rgb.data() + size_t(t) * s * s * 3;
      for (int y = 0; y < s; ++y)
        for (int x = 0; x < s; ++x) {
          const double d2 = (x - cx) * (x - cx) + (y - cy) * (y - cy);
          const bool in_blob = d2 <= radius * radius;
          for (int c = 0; c < 3; ++c) {
            const int noise = int(rng.UniformInt(-20, 20));
            const int v = in_blob ? 230 + noise / 2 : base + noise;
            frame[(size_t(y) * s + x) * 3 + c] = uint8_t(std::clamp(v, 0, 255));
          }
        }
      cx = std::clamp(cx + rng.Uniform(-1, 1), 0.0, double(s - 1));
      cy = std::clamp(cy + rng.Uniform(-1, 1), 0.0, double(s - 1));
      // random obstacles in the grid: mostly free, some occupied, some unknown
      int8_t* grid = w.occupancy.data() + size_t(t) * g * g;
      for (int c = 0; c < g * g; ++c) {
        const double u = rng.Uniform01();
        grid[c] = u < 0.1 ? int8_t(100) : (u < 0.15 ? int8_t(-1) : int8_t(0));
      }
    }
    w.tau = {float(rng.Uniform(0.5, 6.0)), float(rng.Uniform(-2.0, 2.0))};
    w.deltas.resize(size_t(shape.l) * 2);
    SyntheticDeltas(side, w.tau[0] - 3.0f, shape.l, w.deltas.data());
    windows.Add(std::move(w));
  }
  return windows;
}

}  // namespace g2p::model
