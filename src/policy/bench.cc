#include "g2p/policy/bench.h"

#include <algorithm>
#include <filesystem>
#include <memory>

#include <nlohmann/json.hpp>

#include "g2p/core/fileio.h"
#include "g2p/core/percentile.h"
#include "g2p/model/predictor.h"
#include "g2p/policy/episode.h"
#include "g2p/policy/gesture2path_policy.h"

namespace g2p::policy {
std::string PolicyBenchResult::ToJson() const {
  nlohmann::ordered_json j;
  j["resolution"] = resolution;
  j["k"] = k;
  j["steps"] = steps;
  j["cycle_ms_p50"] = cycle_ms_p50;
  j["cycle_ms_p99"] = cycle_ms_p99;
  j["net_ms_p50"] = net_ms_p50;
  j["net_ms_p99"] = net_ms_p99;
  j["mpc_ms_p50"] = mpc_ms_p50;
  j["mpc_ms_p99"] = mpc_ms_p99;
  return j.dump();
}

PolicyBenchResult BenchPolicy(const PolicyBenchOptions& o) {
  // an untrained network of the requested shape
  model::NetConfig net;
  net.k = o.k;
  net.l = o.l;
  net.image_size = o.resolution;
  net.grid_size = o.resolution;
  const std::string ckpt =
      (std::filesystem::temp_directory_path() / "g2p_bench_policy.pt").string();
  model::WriteRandomCheckpoint(ckpt, net, 0);
  sim::SimConfig sc;
  sc.camera.resolution = o.resolution;
  sc.occupancy.size = o.resolution;
  sc.occupancy.resolution = 12.8 / o.resolution;
  sim::World world = sim::World::Create(sc);
  Gesture2PathConfig gc;
  gc.period = 1;
  gc.handover_radius_m = 0.0;
  gc.max_net_ms = 1e9;
  Gesture2PathPolicy policy(LoadDeltaPredictor(ckpt, o.threads), gc, mpc::MpcConfig{});
  std::filesystem::remove(ckpt);
  const sim::Scenario scenario = sim::MakeScenario(sim::ScenarioConfig{}, sc.room, sim::Gesture::kLeft,
                                                   0, sim::Pool::kEval, 1);
  // the episode runner with the first-reach rule: a new episode whenever the goal is reached
  EpisodeOptions eo;
  eo.max_time_s = 1e9;
  eo.stop.at_goal = StopRule::AtGoal::kFirstReach;
  auto run = std::make_unique<EpisodeRecorder>(world, scenario, 1, eo, policy.name());
  policy.Reset(scenario.goal, 1);
  std::vector<double> cycle, netms, mpcms;
  for (int i = 0; i < o.steps + 10; ++i) {
    const Twist cmd = policy.Act(run->observation());
    if (i >= 10) {
      cycle.push_back(policy.record().cycle_ms);
      netms.push_back(policy.record().net_ms);
      mpcms.push_back(policy.record().mpc_ms);
    }
    run->Step(cmd, &policy.record());
    if (run->done()) run = std::make_unique<EpisodeRecorder>(world, scenario, 1, eo, policy.name());
  }
  PolicyBenchResult r;
  r.resolution = o.resolution;
  r.k = o.k;
  r.steps = o.steps;
  r.cycle_ms_p50 = Percentile(cycle, 0.5);
  r.cycle_ms_p99 = Percentile(cycle, 0.99);
  r.net_ms_p50 = Percentile(netms, 0.5);
  r.net_ms_p99 = Percentile(netms, 0.99);
  r.mpc_ms_p50 = Percentile(mpcms, 0.5);
  r.mpc_ms_p99 = Percentile(mpcms, 0.99);
  return r;
}

}  // namespace g2p::policy
