g2p_test(NAME mpc_derivatives_test SOURCES derivatives_test.cc DEPS g2p::mpc g2p::mpc_reference LABELS mpc)
g2p_test(NAME mpc_ilqr_test SOURCES ilqr_test.cc DEPS g2p::mpc g2p::mpc_reference LABELS mpc)
g2p_test(NAME mpc_reference_test SOURCES reference_test.cc DEPS g2p::mpc g2p::mpc_reference LABELS mpc)
g2p_test(NAME mpc_closed_loop_test SOURCES closed_loop_test.cc DEPS g2p::mpc g2p::mpc_reference LABELS mpc)
# its own binary: it replaces the global operator new to count allocations
g2p_test(NAME mpc_allocation_test SOURCES allocation_test.cc DEPS g2p::mpc g2p::mpc_reference LABELS mpc)
g2p_test(NAME mpc_social_cost_test SOURCES social_cost_test.cc DEPS g2p::mpc g2p::mpc_reference LABELS mpc)
