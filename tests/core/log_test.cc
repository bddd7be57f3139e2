#include "g2p/core/log.h"

#include <gtest/gtest.h>

#include <string>

#include "g2p/core/error.h"

namespace g2p {
namespace {

TEST(Log, InitSetsTheLevelByNameAndInstallsTheProjectLogger) {
  log::Init("debug");
  EXPECT_EQ(spdlog::get_level(), spdlog::level::debug);
  ASSERT_NE(spdlog::default_logger(), nullptr);
  EXPECT_EQ(spdlog::default_logger()->name(), "g2p");
  log::Init("warn");
  EXPECT_EQ(spdlog::get_level(), spdlog::level::warn);
  log::Init("off");
  EXPECT_EQ(spdlog::get_level(), spdlog::level::off);
  log::Init();  // default: info; a second install is not an error
  EXPECT_EQ(spdlog::get_level(), spdlog::level::info);
}

TEST(Log, UnknownLevelIsAnErrorListingTheKnownOnes) {
  try {
    log::Init("verbose");
    FAIL() << "an unknown level was accepted";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("unknown log level 'verbose'"), std::string::npos) << m;
    EXPECT_NE(m.find("trace, debug, info, warn, error or off"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace g2p
