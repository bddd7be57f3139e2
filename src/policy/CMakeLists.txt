g2p_module(NAME policy
  SOURCES mpc_policy.cc gesture2path_policy.cc expert_policy.cc episode.cc bench.cc
  DEPS g2p::core g2p::grid g2p::mpc g2p::sim g2p::judge g2p::expert g2p::data
  PRIVATE_DEPS g2p::model)
