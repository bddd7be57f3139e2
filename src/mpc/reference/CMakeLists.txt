# g2p_mpc_reference: scene generator and IPOPT reference solver, for tests, benchmarks and the
# CLI's verification commands (`bench mpc`). g2p_mpc itself does not link IPOPT.
add_library(g2p_mpc_reference STATIC scenes.cc ipopt_reference.cc compare.cc bench.cc)
add_library(g2p::mpc_reference ALIAS g2p_mpc_reference)
target_link_libraries(g2p_mpc_reference PUBLIC g2p::mpc nlohmann_json::nlohmann_json PRIVATE PkgConfig::IPOPT)
set_target_properties(g2p_mpc_reference PROPERTIES POSITION_INDEPENDENT_CODE ON)
g2p_apply_flags(g2p_mpc_reference)
# IPOPT's headers are not ours: keep their warnings out
target_include_directories(g2p_mpc_reference SYSTEM PRIVATE ${IPOPT_INCLUDE_DIRS})
# the CLI's `bench mpc` compares against IPOPT: link the reference into it once it exists
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR}
  CALL target_link_libraries gesture2path PRIVATE g2p::mpc_reference)
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR}
  CALL target_compile_definitions gesture2path PRIVATE G2P_HAVE_MPC_REFERENCE)
