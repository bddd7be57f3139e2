#pragma once
// Helpers shared by the policy tests (tests/policy/*_test.cc): the test room's sim config, a
// scenario per gesture, the command-limit check and the fixture holding one World per suite.

#include <gtest/gtest.h>

#include <cmath>

#include "g2p/mpc/mpc_controller.h"
#include "g2p/policy/episode.h"
#include "g2p/sim/world.h"
#include "g2p_test_support.h"

namespace g2p::policy {

inline sim::SimConfig TestSim() {
  sim::SimConfig c;
  c.occupancy.size = 128;
  c.occupancy.resolution = 0.1;
  return c;
}

inline sim::Scenario ScenarioFor(sim::Gesture g, int participant = 1, uint64_t seed = 5) {
  sim::ScenarioConfig sc;
  sc.distractor_probability = 0.0;
  return sim::MakeScenario(sc, sim::RoomConfig{}, g, participant, sim::Pool::kEval, seed);
}

inline void ExpectCommandsWithinLimits(const EpisodeLog& log, const RobotDescription& robot) {
  for (const auto& s : log.steps) {
    ASSERT_TRUE(s.command.IsFinite()) << "t=" << s.t;
    EXPECT_LE(s.command.v, robot.v_max + 1e-9);
    EXPECT_GE(s.command.v, robot.v_min - 1e-9);
    EXPECT_LE(std::abs(s.command.w), robot.w_max + 1e-9);
  }
}

// one World (TestSim) per test suite
class PolicyTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { world_ = new sim::World(sim::World::Create(TestSim())); }
  static void TearDownTestSuite() {
    delete world_;
    world_ = nullptr;
  }
  inline static sim::World* world_ = nullptr;
};

}  // namespace g2p::policy
