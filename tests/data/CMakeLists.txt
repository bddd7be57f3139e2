# one file per header with logic (shared helpers in data_test_support.h)
g2p_test(NAME data_test SOURCES dataset_test.cc episode_test.cc sampler_test.cc window_test.cc
         DEPS g2p::data LABELS data)
