#include "g2p/core/pose2.h"

#include <gtest/gtest.h>

#include "g2p/core/rng.h"

namespace g2p {
namespace {

Pose2 RandomPose(Rng& rng) {
  return {rng.Uniform(-5, 5), rng.Uniform(-5, 5), rng.Uniform(-3.14, 3.14)};
}

void ExpectNear(const Pose2& a, const Pose2& b, double tol = 1e-12) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(WrapAngle(a.theta - b.theta), 0.0, tol);
}

TEST(WrapAngle, MapsIntoHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(WrapAngle(0.0), 0.0);
  EXPECT_NEAR(WrapAngle(3 * std::numbers::pi / 2), -std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(WrapAngle(-3 * std::numbers::pi / 2), std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(WrapAngle(std::numbers::pi), -std::numbers::pi, 1e-12);
  EXPECT_NEAR(WrapAngle(10 * 2 * std::numbers::pi + 0.25), 0.25, 1e-9);
}

TEST(Pose2, ComposeWithInverseIsIdentity) {
  Rng rng(1);
  for (int i = 0; i < 100; ++i) {
    const Pose2 a = RandomPose(rng);
    ExpectNear(a * a.Inverse(), Pose2());
    ExpectNear(a.Inverse() * a, Pose2());
    ExpectNear(a.Inverse().Inverse(), a);
  }
}

TEST(Pose2, ComposeIsAssociativeAndActsOnPoints) {
  Rng rng(2);
  for (int i = 0; i < 100; ++i) {
    const Pose2 a = RandomPose(rng), b = RandomPose(rng), c = RandomPose(rng);
    ExpectNear((a * b) * c, a * (b * c), 1e-10);
    const Eigen::Vector2d p(rng.Uniform(-3, 3), rng.Uniform(-3, 3));
    EXPECT_TRUE(((a * b) * p).isApprox(a * (b * p), 1e-12));
    EXPECT_TRUE(a.InverseTransformPoint(a * p).isApprox(p, 1e-12));
    EXPECT_TRUE(a.Inverse().TransformPoint(p).isApprox(a.InverseTransformPoint(p), 1e-12));
    EXPECT_TRUE((a.rotation() * p + a.translation()).isApprox(a * p, 1e-12));
  }
}

TEST(Pose2, TransformsFollowRep103) {
  // a robot at (1, 2) facing +y: a point 1 m ahead of it is at (1, 3); 1 m to its left at (0, 2)
  const Pose2 X_WR(1, 2, std::numbers::pi / 2);
  EXPECT_TRUE((X_WR * Eigen::Vector2d(1, 0)).isApprox(Eigen::Vector2d(1, 3), 1e-12));
  EXPECT_TRUE((X_WR * Eigen::Vector2d(0, 1)).isApprox(Eigen::Vector2d(0, 2), 1e-12));
  EXPECT_TRUE(X_WR.RotateVector({1, 0}).isApprox(Eigen::Vector2d(0, 1), 1e-12));
}

TEST(Pose2, InterpolateTakesTheShortArc) {
  const Pose2 a(0, 0, 3.0), b(2, 4, -3.0);
  const Pose2 m = Pose2::Interpolate(a, b, 0.5);
  EXPECT_DOUBLE_EQ(m.x, 1.0);
  EXPECT_DOUBLE_EQ(m.y, 2.0);
  // halfway between 3.0 and -3.0 through pi, not through 0
  EXPECT_NEAR(std::abs(m.theta), std::numbers::pi, 1e-9);
  ExpectNear(Pose2::Interpolate(a, b, 0.0), a);
  ExpectNear(Pose2::Interpolate(a, b, 1.0), b);
}

TEST(Pose2, FiniteChecks) {
  EXPECT_TRUE(Pose2(1, 2, 3).IsFinite());
  EXPECT_FALSE(Pose2(std::nan(""), 0, 0).IsFinite());
  EXPECT_FALSE((Twist{0.1, INFINITY}).IsFinite());
}

}  // namespace
}  // namespace g2p
