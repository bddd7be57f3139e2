#pragma once
/// Training windows: the unit the network learns from (paper Fig. 4).
///
/// A window at step n of a trajectory holds the k past observations s_{n-k+1..n} (oldest first)
/// and the l future position deltas delta_{n+1..n+l}, delta_i = p_i - p_{i-1}, all expressed in
/// the robot frame at step n (x forward, y left), so the same gesture gives the same label wherever
/// the room is. tau = g - p_n in the same frame. This header is shared by `data` (which makes
/// windows from HDF5 demonstrations) and `model` (which turns them into tensors).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace g2p::data {

struct WindowShape {
  int k = 10;            // history length (observations per window)
  int l = 10;            // prediction length (deltas per window)
  int image_size = 64;   // RGB frames are image_size x image_size x 3
  int grid_size = 64;    // occupancy grids are grid_size x grid_size
  // the observation channels the windows carry (WindowOptions::inputs), and the mirror sign of
  // each of their values, concatenated in that order: input_dim() values per step
  std::vector<std::string> inputs{};
  std::vector<float> input_mirror{};
  int input_dim() const { return int(input_mirror.size()); }
  bool operator==(const WindowShape&) const = default;
};

/// Window::since_onset_s of a window whose demonstration has no (recorded) gesture onset.
inline constexpr double kNoOnset = -1e9;

struct Window {
  std::vector<uint8_t> rgb;        // k * image_size * image_size * 3, frame-major, HWC, oldest first
  std::vector<int8_t> occupancy;   // k * grid_size * grid_size, values 0 / 100 / -1
  std::array<float, 2> tau{};      // g - p_n in the robot frame at step n, metres
  std::vector<float> deltas;       // l * 2: (dx, dy) per future step in the robot frame at n, metres
  std::vector<float> inputs;       // k * input_dim: the channels of WindowShape::inputs, oldest first
  std::string gesture;             // the demonstration's gesture ("left", "circle", ...)
  double since_onset_s = kNoOnset;  // s from the gesture onset to step n (kNoOnset: unknown)
  bool head_only = false;  // its deltas are no target: it trains the gesture head only
};

/// A random-access set of windows (e.g. every window of the training split of some HDF5 files).
/// Get() must be safe to call from several threads at once.
class WindowSource {
 public:
  virtual ~WindowSource() = default;
  virtual WindowShape shape() const = 0;
  virtual int64_t size() const = 0;
  virtual void Get(int64_t index, Window* out) const = 0;
  /// Seconds from the demonstration's gesture onset to the window's step n (negative before the
  /// onset), without reading the window; kNoOnset when unknown. Used to weight and to score the
  /// windows in which the gesture decides the answer.
  virtual double SinceOnset(int64_t index) const {
    (void)index;
    return kNoOnset;
  }
  /// The gesture of the window's demonstration, without reading the window ("" when unknown).
  virtual std::string GestureOf(int64_t index) const {
    (void)index;
    return {};
  }
  /// The demonstration the window belongs to (windows of one demo share their frames); the
  /// demo-major batch order groups by it. Default: every window its own group.
  virtual int64_t DemoOf(int64_t index) const { return index; }
};

/// Windows held in memory (tests, small datasets).
class InMemoryWindows : public WindowSource {
 public:
  explicit InMemoryWindows(WindowShape shape) : shape_(shape) {}
  void Add(Window w) { windows_.push_back(std::move(w)); }
  WindowShape shape() const override { return shape_; }
  int64_t size() const override { return static_cast<int64_t>(windows_.size()); }
  void Get(int64_t index, Window* out) const override { *out = windows_.at(size_t(index)); }
  double SinceOnset(int64_t index) const override {
    return windows_.at(size_t(index)).since_onset_s;
  }
  std::string GestureOf(int64_t index) const override { return windows_.at(size_t(index)).gesture; }

 private:
  WindowShape shape_;
  std::vector<Window> windows_;
};

}  // namespace g2p::data
