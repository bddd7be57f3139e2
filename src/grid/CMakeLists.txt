g2p_module(NAME grid
  SOURCES occupancy_grid.cc distance_field.cc map_io.cc render.cc benchmark.cc
          global_planner.cc
  DEPS g2p::core Eigen3::Eigen
  PRIVATE_DEPS yaml-cpp PkgConfig::CAIRO)
