g2p_test(NAME data_test SOURCES dataset_test.cc DEPS g2p::data LABELS data)
