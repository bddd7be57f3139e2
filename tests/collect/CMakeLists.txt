g2p_test(NAME collect_test SOURCES collect_test.cc DEPS g2p::collect LABELS data)
