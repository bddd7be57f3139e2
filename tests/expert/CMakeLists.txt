g2p_test(NAME expert_test SOURCES teleoperator_test.cc truth_test.cc DEPS g2p::expert LABELS expert)
