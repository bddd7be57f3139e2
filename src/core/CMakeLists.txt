g2p_module(NAME core
  SOURCES rng.cc config.cc fileio.cc progress.cc log.cc canvas.cc gesture.cc channel.cc
          output_guard.cc mcap.cc
  DEPS Eigen3::Eigen yaml-cpp spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json
  PRIVATE_DEPS PkgConfig::CAIRO PkgConfig::ZSTD ZLIB::ZLIB)
