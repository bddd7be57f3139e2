// iLQR against the IPOPT reference on 20 seeded random scenes: from the same initial guess (the
// controller's warm start at sampled cycles of the closed loop) iLQR's final cost is within 1% of
// IPOPT's, or lower. Printed per scene.

#include <gtest/gtest.h>

#include <cstdio>

#include "g2p/mpc/reference/compare.h"

namespace g2p::mpc::reference {
namespace {

TEST(ReferenceTest, IlqrWithinOnePercentOfIpoptOnTwentyScenes) {
  constexpr int kScenes = 20;
  int sampled = 0, with_collision = 0;
  double worst = -1e9;
  std::printf("scene  obstacles  cycles  gap_max%%  ilqr_ms(max)  ipopt_ms(max)\n");
  for (int i = 0; i < kScenes; ++i) {
    const Scene scene = MakeRandomScene(7, i);
    const double goal_distance = (scene.goal - scene.start.translation()).norm();
    ASSERT_GE(goal_distance, 3.0);
    ASSERT_LE(goal_distance, 8.0);
    ASSERT_GE(scene.obstacles.size(), 1u);
    ASSERT_LE(scene.obstacles.size(), 5u);
    // cycles 0, 12, 24 of the closed loop: where the obstacles are (IPOPT is slow, see docs)
    const SceneComparison c = CompareOnScene(scene, MpcConfig{}, 12, IpoptOptions{}, {}, 3);
    double ilqr_ms = 0, ipopt_ms = 0;
    for (const CycleComparison& cc : c.cycles) {
      EXPECT_LE(cc.gap_pct, 1.0) << "scene " << i << " cycle " << cc.cycle << ": iLQR "
                                 << cc.ilqr_cost << " vs IPOPT " << cc.ipopt_cost;
      EXPECT_LE(cc.ilqr_cost, cc.initial_cost + 1e-12);
      ilqr_ms = std::max(ilqr_ms, cc.ilqr_ms);
      ipopt_ms = std::max(ipopt_ms, cc.ipopt_ms);
      with_collision += cc.collision_active;
      ++sampled;
    }
    worst = std::max(worst, c.gap_pct_max);
    std::printf("%5d  %9zu  %6zu  %8.4f  %12.3f  %13.1f\n", i, scene.obstacles.size(),
                c.cycles.size(), c.gap_pct_max, ilqr_ms, ipopt_ms);
  }
  std::printf("worst gap %.4f%% over %d sampled cycles (%d with the collision term active)\n",
              worst, sampled, with_collision);
  // the comparison must exercise the obstacles, not only free driving
  EXPECT_GE(with_collision, 20);
}

}  // namespace
}  // namespace g2p::mpc::reference
