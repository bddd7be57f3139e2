#include "g2p/core/error.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace g2p {
namespace {

TEST(Error, FailThrowsTheFormattedMessage) {
  try {
    Fail("{}: expected {} values, got {:.1f}", "obs/pose", 3, 2.5);
    FAIL() << "Fail returned";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "obs/pose: expected 3 values, got 2.5");
  }
  // a g2p::Error is a std::runtime_error (callers may catch either)
  EXPECT_THROW(Fail("x"), std::runtime_error);
}

TEST(Error, RequireThrowsOnlyWhenTheConditionFails) {
  EXPECT_NO_THROW(Require(true, "never {}", 1));
  try {
    Require(1 + 1 == 3, "lr must be > 0, got {}", -0.5);
    FAIL() << "Require accepted a false condition";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "lr must be > 0, got -0.5");
  }
}

}  // namespace
}  // namespace g2p
