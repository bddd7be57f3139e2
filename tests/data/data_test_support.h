#pragma once
// Helpers shared by the data tests (tests/data/*_test.cc): a synthetic demonstration.

#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>

#include "g2p/data/episode.h"

namespace g2p::data {

// a synthetic demo: frame t has every rgb byte = (t + index) % 256 and every cell = t % 100; the
// robot drives a quarter circle
inline Episode MakeEpisode(int64_t index, int T, const std::string& gesture,
                           const std::string& split, int image = 8, int grid = 6) {
  Episode e;
  e.index = index;
  e.image_size = image;
  e.grid_size = grid;
  e.gesture = gesture;
  e.participant = "train-" + std::to_string(index % 3);
  e.split = split;
  e.seed = 0xF000000000000000ull + uint64_t(index);  // above INT64_MAX on purpose
  e.retries = int(index % 2);
  e.judge_passed = true;
  e.judge_score = 0.5 + 0.01 * double(index);
  e.verdict_json = R"({"passed": true})";
  e.scenario_json = R"({"gesture": ")" + gesture + R"("})";
  for (int t = 0; t < T; ++t) {
    e.rgb.insert(e.rgb.end(), size_t(image * image * 3), uint8_t((t + index) % 256));
    e.occupancy.insert(e.occupancy.end(), size_t(grid * grid), int8_t(t % 100));
    const double a = 0.05 * t;
    e.pose.insert(e.pose.end(), {3.0 * std::sin(a), 3.0 * (1 - std::cos(a)), a});
    e.goal.insert(e.goal.end(), {5.0, 4.0});
    e.actions.insert(e.actions.end(), {0.5, 0.1 * t});
    e.person.insert(e.person.end(), {1.0, 2.0, std::numbers::pi});
  }
  return e;
}

// `e` with two observation channels: "speed" (2 values per sample: t, -t; mirror +1, -1) and
// "bump" (1 value: 10 * index + t)
inline Episode WithChannels(Episode e) {
  for (int64_t t = 0; t < e.length(); ++t) {
    const float speed[2] = {float(t), -float(t)}, mirror[2] = {1.f, -1.f};
    const float bump = float(10 * e.index + t);
    std::vector<Channel> obs;
    SetChannel(&obs, "speed", speed, mirror);
    SetChannel(&obs, "bump", std::span<const float>(&bump, 1));
    e.AppendChannels(obs);
  }
  return e;
}

}  // namespace g2p::data
