g2p_module(NAME mpc
  SOURCES model.cc costs.cc ilqr.cc mpc_controller.cc global_path.cc plot.cc
  DEPS g2p::core g2p::grid Eigen3::Eigen)

# IPOPT reference (verification only: tests, the bench and `gesture2path bench mpc`), kept out of
# g2p_mpc so the controller itself never links IPOPT.
pkg_check_modules(IPOPT IMPORTED_TARGET ipopt)
if(IPOPT_FOUND AND NOT G2P_FUZZ)  # the fuzz build has no CLI to link it into
  add_subdirectory(reference)
endif()
