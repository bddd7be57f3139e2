g2p_test(NAME expert_test SOURCES expert_test.cc DEPS g2p::expert LABELS expert)
