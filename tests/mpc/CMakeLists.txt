# one file per header with logic (tests/mpc/<name>_test.cc; the IPOPT reference library's headers
# g2p/mpc/reference/<name>.h in tests/mpc/reference/<name>_test.cc)
g2p_test(NAME mpc_costs_test SOURCES costs_test.cc model_test.cc plot_test.cc
         DEPS g2p::mpc g2p::mpc_reference LABELS mpc)
g2p_test(NAME mpc_ilqr_test SOURCES ilqr_test.cc mpc_controller_test.cc
         DEPS g2p::mpc g2p::mpc_reference LABELS mpc)
g2p_test(NAME mpc_reference_test
         SOURCES reference/compare_test.cc reference/scenes_test.cc reference/ipopt_reference_test.cc
                 reference/bench_test.cc
         DEPS g2p::mpc g2p::mpc_reference LABELS mpc)
g2p_test(NAME mpc_closed_loop_test SOURCES closed_loop_test.cc DEPS g2p::mpc g2p::mpc_reference LABELS mpc)
# its own binary: it replaces the global operator new to count allocations
g2p_test(NAME mpc_allocation_test SOURCES allocation_test.cc DEPS g2p::mpc g2p::mpc_reference LABELS mpc)
g2p_test(NAME mpc_global_path_test SOURCES global_path_test.cc DEPS g2p::mpc LABELS mpc)
g2p_test(NAME mpc_social_cost_test SOURCES social_cost_test.cc DEPS g2p::mpc g2p::mpc_reference LABELS mpc)
