g2p_test(NAME eval_stats_test SOURCES stats_test.cc figures_test.cc metrics_test.cc paper_stats_test.cc
         DEPS g2p::eval)
g2p_test(NAME eval_paper_config_test SOURCES paper_config_test.cc project_config_test.cc
         DEPS g2p::eval)
g2p_test(NAME eval_study_test SOURCES study_test.cc DEPS g2p::eval g2p::model LABELS eval)
g2p_test(NAME eval_env_test SOURCES env_test.cc policies_test.cc trace_test.cc
  DEPS g2p::eval PkgConfig::ZSTD)
