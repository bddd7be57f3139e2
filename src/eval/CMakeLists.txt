find_package(Boost 1.74 REQUIRED)
g2p_module(NAME eval
  SOURCES stats.cc figures.cc
  DEPS g2p::core Boost::headers)
