g2p_test(NAME core_test
  SOURCES pose2_test.cc rng_test.cc config_test.cc fileio_test.cc progress_test.cc canvas_test.cc
          gesture_test.cc clock_test.cc error_test.cc log_test.cc percentile_test.cc robot_test.cc
          channel_test.cc output_guard_test.cc mcap_test.cc encode_test.cc
  DEPS g2p::core PkgConfig::ZSTD ZLIB::ZLIB)
