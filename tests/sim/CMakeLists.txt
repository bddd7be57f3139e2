# LABELS is given explicitly: with an empty label list g2p_test's PROPERTIES would swallow the
# ENVIRONMENT entry that carries G2P_CLI.
g2p_test(NAME sim_test
  SOURCES person_test.cc lidar_test.cc scenario_test.cc world_test.cc config_test.cc scene_test.cc
          figures_test.cc benchmark_test.cc bvh_test.cc bystander_test.cc
          crowd_test.cc
  DEPS g2p::sim LABELS sim)
# counts global operator new, so it lives in its own executable
g2p_test(NAME sim_alloc_test SOURCES alloc_test.cc DEPS g2p::sim LABELS sim)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.cc)
  g2p_test(NAME sim_cli_test SOURCES cli_test.cc DEPS g2p::sim LABELS sim)
  add_dependencies(sim_cli_test gesture2path)
endif()
