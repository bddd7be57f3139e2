// The one robot description (g2p/core/robot.h): validation, the disc, the base centre, YAML.
#include "g2p/core/robot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "g2p/core/config.h"
#include "g2p_test_support.h"

namespace g2p {
namespace {

using test_support::ErrorOf;

TEST(RobotDescription, ValidateNamesTheBadFieldAndValue) {
  EXPECT_EQ(ErrorOf([] { RobotDescription{}.Validate(); }), "<no error>");
  const auto error_after = [](auto edit) {
    RobotDescription r;
    edit(r);
    return ErrorOf([&] { r.Validate(); });
  };
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_NE(error_after([](RobotDescription& r) {
              r.v_min = 0.1;
            }).find("need finite v_min <= 0 < v_max, got [0.1, 1]"),
            std::string::npos);
  EXPECT_NE(error_after([&](RobotDescription& r) { r.v_max = inf; }).find("v_max"),
            std::string::npos);
  EXPECT_NE(error_after([](RobotDescription& r) { r.w_max = -1; }).find("w_max must be finite"),
            std::string::npos);
  EXPECT_NE(error_after([](RobotDescription& r) { r.alpha_max = 0; }).find("alpha_max"),
            std::string::npos);
  EXPECT_NE(error_after([](RobotDescription& r) { r.length = 0; }).find("length"),
            std::string::npos);
  EXPECT_NE(error_after([](RobotDescription& r) { r.x_offset = 2; }).find("x_offset"),
            std::string::npos);
  EXPECT_NE(error_after([](RobotDescription& r) { r.dt = 0; }).find("dt must be in (0, 1] s"),
            std::string::npos);
  EXPECT_NE(error_after([](RobotDescription& r) { r.dt = std::nan(""); }).find("dt"),
            std::string::npos);
}

TEST(RobotDescription, DiscCoversTheBaseFromBaseLink) {
  RobotDescription r;
  EXPECT_DOUBLE_EQ(r.disc_radius(), 0.5 * std::hypot(0.6, 0.5));
  r.x_offset = -0.1;  // base centre behind base_link: the far corner is 0.1 m further away
  const double corner = std::hypot(0.1 + 0.3, 0.25);
  EXPECT_GE(r.disc_radius(), corner);
  EXPECT_NEAR(r.base_centre(Pose2(1, 2, M_PI / 2)).x(), 1.0, 1e-12);
  EXPECT_NEAR(r.base_centre(Pose2(1, 2, M_PI / 2)).y(), 1.9, 1e-12);
}

TEST(RobotDescription, ParsesStrictlyWithItsKeys) {
  const auto r = ParseConfigString<RobotDescription>("v_max: 1.4\ndt: 0.05\n", "robot.yaml");
  EXPECT_EQ(r.v_max, 1.4);
  EXPECT_EQ(r.dt, 0.05);
  EXPECT_EQ(r.w_max, RobotDescription{}.w_max) << "defaults for what the file leaves out";
  EXPECT_NE(
      ErrorOf([] { ParseConfigString<RobotDescription>("vmax: 1\n", "robot.yaml"); }).find("vmax"),
      std::string::npos);
  EXPECT_NE(ErrorOf([] {
              ParseConfigString<RobotDescription>("v_max: .inf\n", "robot.yaml");
            }).find("v_max"),
            std::string::npos);
}

}  // namespace
}  // namespace g2p
