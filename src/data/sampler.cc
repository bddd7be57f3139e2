#include "g2p/data/sampler.h"

#include <cmath>

#include "g2p/core/error.h"
#include "g2p/data/episode.h"

namespace g2p::data {

int64_t WindowCount(int64_t length, int l, bool pad_end) {
  if (length <= 0) return 0;
  if (pad_end) return length;
  return std::max<int64_t>(0, length - l);
}

void HistoryIndices(int64_t n, int k, std::vector<int64_t>* out) {
  out->resize(size_t(k));
  // oldest first; before the first sample the first observation repeats
  for (int j = 0; j < k; ++j) (*out)[size_t(j)] = std::max<int64_t>(0, n - (k - 1) + j);
}

void WindowTargets(std::span<const double> pose, std::span<const double> goal, int64_t n, int l,
                   std::array<float, 2>* tau, std::vector<float>* deltas) {
  const int64_t T = int64_t(pose.size() / 3);
  Require(n >= 0 && n < T, "window step {} is outside the trajectory of {} samples", n, T);
  Require(goal.size() == size_t(2 * T), "goal has {} values, expected {}", goal.size(), 2 * T);
  // rotation into the robot frame at step n: R(theta_n)^T
  const double c = std::cos(pose[3 * n + 2]), s = std::sin(pose[3 * n + 2]);
  auto to_robot = [&](double dx, double dy, float* out) {
    out[0] = float(c * dx + s * dy);
    out[1] = float(-s * dx + c * dy);
  };
  to_robot(goal[2 * n] - pose[3 * n], goal[2 * n + 1] - pose[3 * n + 1], tau->data());
  deltas->assign(size_t(2 * l), 0.0f);
  // deltas past the last pose stay zero: the robot stays where it stopped
  for (int j = 0; j < l; ++j) {
    const int64_t i = n + 1 + j;
    if (i >= T) break;
    to_robot(pose[3 * i] - pose[3 * (i - 1)], pose[3 * i + 1] - pose[3 * (i - 1) + 1],
             &(*deltas)[size_t(2 * j)]);
  }
}

void Episode::AppendChannels(const std::vector<Channel>& obs) {
  if (channels.empty())
    for (const Channel& c : obs)
      channels.push_back({c.name, int(c.values.size()),
                          MirrorSigns(c.mirror, c.values.size(), "obs/" + c.name), {}});
  const size_t sample = channels.empty() ? 0 : channels[0].values.size() / size_t(channels[0].dim);
  Require(obs.size() == channels.size(), "episode {}: {} channels at sample {}, {} at the first",
          name(), obs.size(), sample, channels.size());
  for (size_t i = 0; i < obs.size(); ++i) {
    ChannelTrack& t = channels[i];
    Require(obs[i].name == t.name && int(obs[i].values.size()) == t.dim,
            "episode {}: channel {} is '{}' ({} values) at sample {}, '{}' ({}) at the first",
            name(), i, obs[i].name, obs[i].values.size(), sample, t.name, t.dim);
    t.values.insert(t.values.end(), obs[i].values.begin(), obs[i].values.end());
  }
}

void Episode::Validate() const {
  const int64_t T = length();
  Require(T > 0, "episode {}: no samples", name());
  Require(pose.size() == size_t(3 * T), "episode {}: pose has {} values, not a multiple of 3",
          name(), pose.size());
  Require(image_size > 0 && grid_size > 0, "episode {}: image_size and grid_size must be > 0",
          name());
  auto check = [&](size_t got, size_t want, const char* field) {
    Require(got == want, "episode {}: {} has {} values, expected {} for T = {}", name(), field, got,
            want, T);
  };
  check(rgb.size(), size_t(T) * image_size * image_size * 3, "obs/rgb");
  check(occupancy.size(), size_t(T) * grid_size * grid_size, "obs/occupancy");
  check(goal.size(), size_t(2 * T), "obs/goal");
  check(actions.size(), size_t(2 * T), "actions");
  if (!person.empty()) check(person.size(), size_t(3 * T), "person");
  for (size_t i = 0; i < channels.size(); ++i) {
    const ChannelTrack& c = channels[i];
    const std::string where = fmt::format("episode {}: obs/{}", name(), c.name);
    CheckChannelName(c.name, where);
    Require(c.dim > 0, "{}: dim must be > 0, got {}", where, c.dim);
    MirrorSigns(c.mirror, size_t(c.dim), where);
    Require(c.values.size() == size_t(T) * size_t(c.dim),
            "{} has {} values, expected {} for T = {} and dim {}", where, c.values.size(),
            size_t(T) * size_t(c.dim), T, c.dim);
    for (size_t j = 0; j < i; ++j)
      Require(channels[j].name != c.name, "{}: the channel appears twice", where);
  }
  Require(split == "train" || split == "valid",
          "episode {}: split must be train or valid, got '{}'", name(), split);
  Require(!gesture.empty(), "episode {}: gesture is empty", name());
}

}  // namespace g2p::data
