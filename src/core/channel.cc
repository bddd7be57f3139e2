#include "g2p/core/channel.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "g2p/core/error.h"

namespace g2p {

namespace {
// the fixed fields of an observation (and of a dataset's obs group)
constexpr std::string_view kReserved[] = {"rgb",  "occupancy", "pose",    "goal",       "velocity",
                                          "t",    "step",      "frame_t", "lidar_valid"};
}  // namespace

bool IsReservedChannelName(std::string_view name) {
  return std::find(std::begin(kReserved), std::end(kReserved), name) != std::end(kReserved);
}

void CheckChannelName(std::string_view name, std::string_view where) {
  Require(!name.empty(), "{}: a channel needs a name", where);
  const bool plain = std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
  Require(plain && !std::isdigit(static_cast<unsigned char>(name.front())),
          "{}: channel name '{}' must be letters, digits and '_' (not starting with a digit)",
          where, name);
  Require(!IsReservedChannelName(name), "{}: channel name '{}' is reserved for an observation field",
          where, name);
}

std::vector<float> MirrorSigns(std::span<const float> mirror, size_t dim, std::string_view where) {
  if (mirror.empty()) return std::vector<float>(dim, 1.f);
  Require(mirror.size() == dim, "{}: mirror has {} signs for {} values", where, mirror.size(),
          dim);
  for (float s : mirror)
    Require(s == 1.f || s == -1.f, "{}: mirror signs must be +1 or -1, got {}", where, s);
  return {mirror.begin(), mirror.end()};
}

const Channel* FindChannel(const std::vector<Channel>& channels, std::string_view name) {
  for (const Channel& c : channels)
    if (c.name == name) return &c;
  return nullptr;
}

void SetChannel(std::vector<Channel>* channels, std::string_view name,
                std::span<const float> values, std::span<const float> mirror) {
  for (float v : values)
    Require(std::isfinite(v), "observation: channel '{}' has a non-finite value {}", name, v);
  auto it = std::find_if(channels->begin(), channels->end(),
                         [&](const Channel& c) { return c.name == name; });
  if (it == channels->end()) {
    // a new channel: everything checked before it is added
    CheckChannelName(name, "observation");
    Require(!values.empty(), "observation: channel '{}' has no values", name);
    MirrorSigns(mirror, values.size(), fmt::format("observation channel '{}'", name));
    channels->push_back(Channel{std::string(name), {}, {mirror.begin(), mirror.end()}});
    it = channels->end() - 1;
  } else {
    Require(values.size() == it->values.size(),
            "observation: channel '{}' had {} values, now {}", name, it->values.size(),
            values.size());
  }
  it->values.assign(values.begin(), values.end());
}

}  // namespace g2p
