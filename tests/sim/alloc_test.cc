// World::Step must not allocate after its first call (STYLE.md: structure vs workspace).

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "g2p/sim/world.h"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace g2p::sim {
namespace {

void ExpectNoAllocation(const SimConfig& cfg, Gesture g) {
  World w = World::Create(cfg);
  const Scenario sc = MakeScenario(ScenarioConfig{}, cfg.room, g, 1, Pool::kTrain, 3);
  w.Reset(sc, 3);
  StepInfo info;
  for (int i = 0; i < 3; ++i) w.Step({0.5, 0.1}, &info);
  const long before = g_allocations.load();
  // through the gesture (and for follow, the walk)
  for (int i = 0; i < 80; ++i) w.Step({0.4, i % 20 < 10 ? 0.2 : -0.2}, &info);
  EXPECT_EQ(g_allocations.load() - before, 0) << GestureName(g);
}

TEST(WorldStep, AllocatesNothingAfterTheFirstCall) {
  SimConfig cfg;
  cfg.robot.noise_v_std = 0.01;
  ExpectNoAllocation(cfg, Gesture::kLeft);
  ExpectNoAllocation(cfg, Gesture::kFollow);
  cfg.camera.enabled = false;
  ExpectNoAllocation(cfg, Gesture::kCircle);
}

}  // namespace
}  // namespace g2p::sim
