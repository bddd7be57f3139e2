g2p_module(NAME expert SOURCES teleoperator.cc DEPS g2p::sim g2p::mpc g2p::judge g2p::grid g2p::core)
