g2p_test(NAME grid_test
  SOURCES occupancy_grid_test.cc distance_field_test.cc map_io_test.cc
  DEPS g2p::grid)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.cc)
  g2p_test(NAME grid_cli_test SOURCES cli_test.cc DEPS g2p::grid)
  add_dependencies(grid_cli_test gesture2path)
endif()
