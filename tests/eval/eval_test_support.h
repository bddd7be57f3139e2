#pragma once
// Helpers shared by the eval tests (tests/eval/*_test.cc).

#include <string>

#include "g2p/core/config.h"
#include "g2p/eval/project_config.h"

namespace g2p::eval {

// configs/demo.yaml with short episodes
inline ProjectConfig DemoConfig() {
  ProjectConfig c = LoadConfig<ProjectConfig>(std::string(G2P_SOURCE_DIR) + "/configs/demo.yaml");
  c.policy.max_episode_s = 6;
  return c;
}

}  // namespace g2p::eval
