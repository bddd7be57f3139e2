find_package(Boost 1.74 REQUIRED)
g2p_module(NAME eval
  SOURCES stats.cc figures.cc metrics.cc paper_stats.cc policies.cc study.cc report.cc env.cc
  DEPS g2p::core g2p::sim g2p::judge g2p::policy g2p::collect g2p::data g2p::model Boost::headers)
