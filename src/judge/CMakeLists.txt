g2p_module(NAME judge SOURCES judge.cc DEPS g2p::core Eigen3::Eigen nlohmann_json::nlohmann_json)
