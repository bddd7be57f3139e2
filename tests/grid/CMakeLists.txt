# LABELS is given explicitly: with an empty label list g2p_test's ENVIRONMENT (G2P_CLI) is lost
g2p_test(NAME grid_test
  SOURCES occupancy_grid_test.cc distance_field_test.cc map_io_test.cc render_test.cc benchmark_test.cc
          global_planner_test.cc
  DEPS g2p::grid
  LABELS grid)
g2p_test(NAME grid_cli_test SOURCES cli_test.cc DEPS g2p::grid LABELS grid)
add_dependencies(grid_cli_test gesture2path)
