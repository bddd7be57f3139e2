// Google Benchmark for the MPC: one warm-started 10 Hz cycle next to an obstacle, a cold cycle,
// and the IPOPT reference on the same problem.

#include <benchmark/benchmark.h>

#include "g2p/grid/distance_field.h"
#include "g2p/mpc/mpc_controller.h"
#include "g2p/mpc/reference/ipopt_reference.h"
#include "g2p/mpc/reference/scenes.h"

namespace g2p::mpc {
namespace {

struct Setup {
  reference::Scene scene = reference::MakePersonScene(0.05);
  grid::DistanceField field{scene.grid};
  Pose2 pose{3.6, 4.0, 0.0};  // 1.4 m before the person: the collision term is active
};

void BM_WarmCycle(benchmark::State& state) {
  Setup s;
  MpcConfig config;
  config.horizon = int(state.range(0));
  MpcController mpc(config);
  mpc.Solve(s.pose, Twist{0.6, 0.0}, s.scene.goal, s.field);
  for (auto _ : state) {
    const MpcResult& r = mpc.Solve(s.pose, Twist{0.6, 0.0}, s.scene.goal, s.field);
    benchmark::DoNotOptimize(r.command);
  }
}
BENCHMARK(BM_WarmCycle)->Arg(30)->Arg(50)->Unit(benchmark::kMicrosecond);

void BM_ColdCycle(benchmark::State& state) {
  Setup s;
  MpcController mpc(MpcConfig{});
  for (auto _ : state) {
    mpc.Reset();
    const MpcResult& r = mpc.Solve(s.pose, Twist{0.6, 0.0}, s.scene.goal, s.field);
    benchmark::DoNotOptimize(r.command);
  }
}
BENCHMARK(BM_ColdCycle)->Unit(benchmark::kMicrosecond);

void BM_IpoptSameProblem(benchmark::State& state) {
  Setup s;
  MpcController mpc(MpcConfig{});
  mpc.Solve(s.pose, Twist{0.6, 0.0}, s.scene.goal, s.field);
  const std::vector<Control> guess(mpc.last_initial_guess().begin(),
                                   mpc.last_initial_guess().end());
  for (auto _ : state) {
    const reference::IpoptResult r = reference::SolveWithIpopt(mpc.last_problem(), guess);
    benchmark::DoNotOptimize(r.cost);
  }
}
BENCHMARK(BM_IpoptSameProblem)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace g2p::mpc

BENCHMARK_MAIN();
