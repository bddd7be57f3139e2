#pragma once
/// Training-data augmentation: mirrored windows (used by model::Train when train.mirror is set).

#include <cstdint>
#include <string>
#include <vector>

#include "g2p/data/window.h"

namespace g2p::model {

/// Mirrors a window about the robot's x axis (left <-> right): every RGB frame and occupancy grid
/// is flipped left-right (the camera and the LiDAR sit on the robot's axis, and grid columns run
/// along robot -y, see sim::Observation), tau and the deltas get y -> -y, and the gesture becomes
/// its mirror image ("left" <-> "right"). The result is the window the same room, mirrored, would
/// have given. Throws g2p::Error when the buffers do not match `shape`.
void MirrorWindow(const data::WindowShape& shape, data::Window* w);

/// Colour jitter of `pixels` RGB pixels (interleaved uint8, in place): each colour pulled toward
/// its pixel's grey by the share `desaturate` (0: unchanged, 1: grey), then scaled by `gain`,
/// rounded and clamped to 0..255. model::Train applies one draw per window to all its k frames
/// (train.color_jitter), so people in other shirts and other light look like the demonstrators.
void JitterColors(uint8_t* rgb, size_t pixels, double gain, double desaturate);

/// The gesture a mirrored demonstration shows: left <-> right, none and follow unchanged ("" for
/// circle: a counter-clockwise circle mirrors to a clockwise one, which no gesture asks for).
std::string MirroredGesture(const std::string& gesture);

/// Training data augmentation: the windows of `base`, then a mirrored copy (MirrorWindow) of each
/// window whose gesture is left or right, so each of those demonstrations also teaches the
/// opposite answer, seen from the mirrored room. Index i < base.size() is base window i; the
/// copies follow in base order.
class MirroredWindows : public data::WindowSource {
 public:
  explicit MirroredWindows(const data::WindowSource& base);
  data::WindowShape shape() const override { return base_.shape(); }
  int64_t size() const override { return base_.size() + int64_t(mirrored_.size()); }
  void Get(int64_t index, data::Window* out) const override;
  double SinceOnset(int64_t index) const override { return base_.SinceOnset(BaseIndex(index)); }
  std::string GestureOf(int64_t index) const override;
  int64_t DemoOf(int64_t index) const override { return base_.DemoOf(BaseIndex(index)); }
  /// The base window behind `index` (itself or the window it mirrors).
  int64_t BaseIndex(int64_t index) const;

 private:
  const data::WindowSource& base_;
  std::vector<int64_t> mirrored_;  // base indices of the mirrored copies
};

}  // namespace g2p::model
