#include "g2p/data/sampler.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "data_test_support.h"
#include "g2p/core/error.h"

namespace g2p::data {
namespace {

TEST(SamplerTest, WindowCountsAndHistoryPadding) {
  EXPECT_EQ(WindowCount(30, 10, true), 30);
  EXPECT_EQ(WindowCount(30, 10, false), 20);
  EXPECT_EQ(WindowCount(8, 10, false), 0);
  EXPECT_EQ(WindowCount(0, 10, true), 0);
  std::vector<int64_t> idx;
  HistoryIndices(0, 4, &idx);
  EXPECT_EQ(idx, (std::vector<int64_t>{0, 0, 0, 0}));
  HistoryIndices(2, 4, &idx);
  EXPECT_EQ(idx, (std::vector<int64_t>{0, 0, 1, 2}));
  HistoryIndices(7, 4, &idx);
  EXPECT_EQ(idx, (std::vector<int64_t>{4, 5, 6, 7}));
}

TEST(SamplerTest, DeltasAreInTheRobotFrameAtStepN) {
  // the robot drives along world +y, facing +y: in its own frame every step is (0.1, 0) forward
  std::vector<double> pose, goal;
  for (int t = 0; t < 6; ++t) {
    pose.insert(pose.end(), {2.0, 0.1 * t, std::numbers::pi / 2});
    goal.insert(goal.end(), {1.0, 3.0});
  }
  std::array<float, 2> tau{};
  std::vector<float> deltas;
  WindowTargets(pose, goal, 1, 3, &tau, &deltas);
  ASSERT_EQ(deltas.size(), 6u);
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(deltas[2 * j], 0.1, 1e-6);
    EXPECT_NEAR(deltas[2 * j + 1], 0.0, 1e-6);
  }
  // goal (1, 3) from (2, 0.1) facing +y: 2.9 ahead, 1.0 to the left
  EXPECT_NEAR(tau[0], 2.9, 1e-6);
  EXPECT_NEAR(tau[1], 1.0, 1e-6);
  // near the end: deltas after the last pose are zero
  WindowTargets(pose, goal, 4, 3, &tau, &deltas);
  EXPECT_NEAR(deltas[0], 0.1, 1e-6);
  EXPECT_EQ(deltas[2], 0.0f);
  EXPECT_EQ(deltas[3], 0.0f);
  EXPECT_EQ(deltas[5], 0.0f);
  WindowTargets(pose, goal, 5, 3, &tau, &deltas);
  EXPECT_EQ(deltas, std::vector<float>(6, 0.0f));
  EXPECT_THROW(WindowTargets(pose, goal, 6, 3, &tau, &deltas), Error);
}

TEST(SamplerTest, DeltasSumToTheDisplacement) {
  // the deltas summed and rotated back give p_{n+l} - p_n, whatever the heading
  const Episode e = MakeEpisode(0, 40, "left", "train");
  std::array<float, 2> tau{};
  std::vector<float> deltas;
  const int n = 12, l = 10;
  WindowTargets(e.pose, e.goal, n, l, &tau, &deltas);
  double sx = 0, sy = 0;
  for (int j = 0; j < l; ++j) sx += deltas[2 * j], sy += deltas[2 * j + 1];
  const double th = e.pose[3 * n + 2];
  const double wx = std::cos(th) * sx - std::sin(th) * sy;
  const double wy = std::sin(th) * sx + std::cos(th) * sy;
  EXPECT_NEAR(wx, e.pose[3 * (n + l)] - e.pose[3 * n], 1e-5);
  EXPECT_NEAR(wy, e.pose[3 * (n + l) + 1] - e.pose[3 * n + 1], 1e-5);
}

}  // namespace
}  // namespace g2p::data
