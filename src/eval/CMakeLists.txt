find_package(Boost 1.74 REQUIRED)
g2p_module(NAME eval
  SOURCES stats.cc figures.cc metrics.cc
  DEPS g2p::core g2p::judge Boost::headers)
