#pragma once
/// Observation channels: the low-dimensional sensors (odometry, a bumper, ...), each a named
/// vector of floats per control step, as MuJoCo's sensors are entries of one `sensordata` array.
///
/// One table carries a channel everywhere without per-sensor code: the world fills
/// `sim::Observation::channels`, a collection records each as the dataset field
/// `/data/demo_<i>/obs/<name>` (T, dim) float32, Python sees `obs[name]`, and a network reads
/// the channels named in `train.net.inputs` (their k newest values next to the frames).
/// `mirror` says how each value changes under the left-right mirror of the data augmentation
/// (+1: unchanged, -1: negated, e.g. a yaw rate); empty means +1 for every value.

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace g2p {

struct Channel {
  std::string name;
  std::vector<float> values;  // this step's values; the size is the channel's dimension
  std::vector<float> mirror;  // per value: +1 or -1 under the mirror; empty: all +1
};

/// The channel called `name`, or nullptr.
const Channel* FindChannel(const std::vector<Channel>& channels, std::string_view name);

/// Sets (or appends) the channel `name` to `values` with `mirror` signs. Reuses the existing
/// entry, so a world that sets the same channels every step allocates nothing after the first.
/// Throws g2p::Error when the name is empty, reserved (rgb, occupancy, pose, goal, velocity,
/// t, step: the fixed fields of an observation) or not a plain identifier, when `mirror` is
/// neither empty nor one +1/-1 per value, or when a value is not finite.
void SetChannel(std::vector<Channel>* channels, std::string_view name,
                std::span<const float> values, std::span<const float> mirror = {});

/// Whether `name` is one of the fixed fields of an observation and a dataset's obs group (rgb,
/// occupancy, pose, goal, velocity, t, step), which no channel may take.
bool IsReservedChannelName(std::string_view name);

/// Throws g2p::Error (naming `where` and the channel) unless `name` is a valid channel name.
void CheckChannelName(std::string_view name, std::string_view where);

/// The mirror sign of each of `dim` values (`mirror` expanded: empty -> all +1). Throws
/// g2p::Error naming `where` when `mirror` is neither empty nor `dim` values of +1 or -1.
std::vector<float> MirrorSigns(std::span<const float> mirror, size_t dim, std::string_view where);

}  // namespace g2p
