find_package(Boost 1.74 REQUIRED)
g2p_module(NAME eval
  SOURCES stats.cc figures.cc metrics.cc paper_stats.cc policies.cc study.cc report.cc env.cc
          trace.cc
  DEPS g2p::core g2p::sim g2p::judge g2p::policy g2p::collect g2p::data g2p::model Boost::headers)

# the replay viewer (web/replay.html) compiled in as a string: `study` and `run` write it with
# their data, and the binary needs no file beside it
set(G2P_REPLAY_HTML ${PROJECT_SOURCE_DIR}/web/replay.html)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${G2P_REPLAY_HTML})
file(READ ${G2P_REPLAY_HTML} G2P_REPLAY_TEXT)
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/replay_html.h
     CONTENT "#pragma once\n// generated from web/replay.html by src/eval/CMakeLists.txt\nnamespace g2p::eval {\ninline constexpr char kReplayHtml[] = R\"G2PHTML(@G2P_REPLAY_TEXT@)G2PHTML\";\n}\n"
     @ONLY)
target_include_directories(g2p_eval PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
