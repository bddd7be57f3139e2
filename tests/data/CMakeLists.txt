g2p_test(NAME data_test SOURCES dataset_test.cc DEPS g2p::data LABELS data)
if(TARGET g2p::expert)
  g2p_test(NAME data_collect_test SOURCES collect_test.cc DEPS g2p::data LABELS data)
endif()
