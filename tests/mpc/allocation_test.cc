// Solve allocates nothing on the heap after its first call: a counting global operator new.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "g2p/grid/distance_field.h"
#include "g2p/mpc/ilqr.h"
#include "g2p/mpc/mpc_controller.h"
#include "g2p/mpc/reference/scenes.h"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};

void* CountedAlloc(std::size_t size, std::size_t align) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  void* p = align > alignof(std::max_align_t)
                ? std::aligned_alloc(align, (size + align - 1) / align * align)
                : std::malloc(size ? size : 1);
  if (!p) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t size) { return CountedAlloc(size, 0); }
void* operator new[](std::size_t size) { return CountedAlloc(size, 0); }
void* operator new(std::size_t size, std::align_val_t a) {
  return CountedAlloc(size, std::size_t(a));
}
void* operator new[](std::size_t size, std::align_val_t a) {
  return CountedAlloc(size, std::size_t(a));
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace g2p::mpc {
namespace {

TEST(AllocationTest, CountingWorks) {
  g_allocations = 0;
  g_counting = true;
  auto* v = new std::vector<int>(100);
  g_counting = false;
  delete v;
  EXPECT_GE(g_allocations.load(), 1);  // the counter does see allocations
}

TEST(AllocationTest, ControllerAndSolverAllocateNothingAfterTheFirstCall) {
  const reference::Scene scene = reference::MakePersonScene(0.05);
  const grid::DistanceField field(scene.grid);
  MpcController mpc(MpcConfig{});
  // the first call may allocate (it does not, but the contract allows it)
  mpc.Solve(scene.start, Twist{}, scene.goal, field);

  // a closed loop past the obstacle (warm starts, candidate solves, line searches)
  Pose2 pose = scene.start;
  Twist vel;
  int candidate_cycles = 0;
  g_allocations = 0;
  g_counting = true;
  for (int k = 0; k < 120; ++k) {
    const MpcResult& r = mpc.Solve(pose, vel, scene.goal, field);
    candidate_cycles += r.solves > 1;
    const State n = mpc.model().Step(State(pose.x, pose.y, pose.theta),
                                     Control(r.command.v, r.command.w));
    pose = Pose2(n[0], n[1], n[2]);
    vel = r.command;
  }
  // and the failure paths: NaN input, a reset (cold start)
  mpc.Solve(Pose2(std::nan(""), 0, 0), vel, scene.goal, field);
  mpc.Reset();
  mpc.Solve(pose, vel, scene.goal, field);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_GT(candidate_cycles, 0);  // the loop did exercise the candidate solves

  // the bare solver too
  IlqrSolver solver(30);
  Trajectory traj(30);
  solver.Solve(IlqrOptions{}, mpc.last_problem(), &traj);
  g_allocations = 0;
  g_counting = true;
  for (int k = 0; k < 10; ++k) solver.Solve(IlqrOptions{}, mpc.last_problem(), &traj);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
}

}  // namespace
}  // namespace g2p::mpc
