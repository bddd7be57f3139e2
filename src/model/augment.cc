#include "g2p/model/augment.h"

#include "g2p/core/gesture.h"

#include <algorithm>
#include <cmath>

#include "g2p/core/error.h"

namespace g2p::model {

namespace {

// reverses the columns of each of `rows_total` rows of `width` cells of `channels` bytes
template <class T>
void FlipColumns(T* data, size_t rows_total, size_t width, size_t channels) {
  for (size_t r = 0; r < rows_total; ++r) {
    T* row = data + r * width * channels;
    for (size_t a = 0, b = width - 1; a < b; ++a, --b)
      std::swap_ranges(row + a * channels, row + (a + 1) * channels, row + b * channels);
  }
}

}  // namespace

void JitterColors(uint8_t* rgb, size_t pixels, double gain, double desaturate) {
  const float keep = float(1.0 - desaturate), g = float(gain);
  for (size_t i = 0; i < pixels; ++i) {
    uint8_t* p = rgb + 3 * i;
    const float grey = (float(p[0]) + float(p[1]) + float(p[2])) / 3.f;
    for (int c = 0; c < 3; ++c) {
      const float v = (grey + (float(p[c]) - grey) * keep) * g;
      p[c] = uint8_t(std::clamp(std::lround(v), 0L, 255L));
    }
  }
}

std::string MirroredGesture(const std::string& gesture) {
  const GestureInfo* row = FindGesture(gesture);
  return row ? std::string(row->mirror) : gesture;
}

void MirrorWindow(const data::WindowShape& shape, data::Window* w) {
  const size_t S = size_t(shape.image_size), G = size_t(shape.grid_size);
  Require(w->rgb.size() == size_t(shape.k) * S * S * 3 &&
              w->occupancy.size() == size_t(shape.k) * G * G &&
              w->deltas.size() == size_t(shape.l) * 2,
          "mirror: window has sizes rgb {}, occupancy {}, deltas {}; the shape needs {}, {}, {}",
          w->rgb.size(), w->occupancy.size(), w->deltas.size(), size_t(shape.k) * S * S * 3,
          size_t(shape.k) * G * G, size_t(shape.l) * 2);
  FlipColumns(w->rgb.data(), size_t(shape.k) * S, S, 3);
  FlipColumns(w->occupancy.data(), size_t(shape.k) * G, G, 1);
  w->tau[1] = -w->tau[1];
  for (size_t i = 1; i < w->deltas.size(); i += 2) w->deltas[i] = -w->deltas[i];
  // the input channels by their mirror signs
  const size_t D = size_t(shape.input_dim());
  Require(w->inputs.size() == size_t(shape.k) * D,
          "mirror: window has {} input values; the shape needs k * {} = {}", w->inputs.size(), D,
          size_t(shape.k) * D);
  for (size_t i = 0; i < w->inputs.size(); ++i) w->inputs[i] *= shape.input_mirror[i % D];
  w->gesture = MirroredGesture(w->gesture);
}

MirroredWindows::MirroredWindows(const data::WindowSource& base) : base_(base) {
  for (int64_t i = 0; i < base.size(); ++i) {
    // the windows whose mirror image answers another gesture (left and right)
    const GestureInfo* row = FindGesture(base.GestureOf(i));
    if (row && !row->mirror.empty() && row->mirror != row->name) mirrored_.push_back(i);
  }
}

int64_t MirroredWindows::BaseIndex(int64_t index) const {
  Require(index >= 0 && index < size(), "mirrored windows: index {} is outside [0, {})", index,
          size());
  return index < base_.size() ? index : mirrored_[size_t(index - base_.size())];
}

void MirroredWindows::Get(int64_t index, data::Window* out) const {
  base_.Get(BaseIndex(index), out);
  if (index >= base_.size()) MirrorWindow(base_.shape(), out);
}

std::string MirroredWindows::GestureOf(int64_t index) const {
  const std::string g = base_.GestureOf(BaseIndex(index));
  return index < base_.size() ? g : MirroredGesture(g);
}

}  // namespace g2p::model
