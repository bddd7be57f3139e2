#include "g2p/core/progress.h"

#include <gtest/gtest.h>

namespace g2p {
namespace {

TEST(Progress, PlainLineHasCountRateAndEta) {
  Progress p("collect", 100, "episodes");
  p.set_tty(false);
  p.Update(25, "retries 1");
  const std::string line = p.Line(10.0);
  EXPECT_NE(line.find("collect 25/100 episodes (25%)"), std::string::npos) << line;
  EXPECT_NE(line.find("2.5 episodes/s"), std::string::npos) << line;
  EXPECT_NE(line.find("ETA 30.0s"), std::string::npos) << line;
  EXPECT_NE(line.find("| retries 1"), std::string::npos) << line;
  EXPECT_EQ(line.find('#'), std::string::npos);  // no bar off a terminal
  p.Finish();
}

TEST(Progress, TerminalLineHasABar) {
  Progress p("train", 4, "epochs");
  p.set_tty(true);
  p.Update(2);
  const std::string line = p.Line(100.0);
  EXPECT_NE(line.find("[############............]"), std::string::npos) << line;
  EXPECT_NE(line.find("50.00 s/epochs"), std::string::npos) << line;
  p.set_tty(false);
}

TEST(Progress, FormatsDurations) {
  EXPECT_EQ(FormatDuration(12.34), "12.3s");
  EXPECT_EQ(FormatDuration(185), "3m05s");
  EXPECT_EQ(FormatDuration(3720), "1h02m");
}

}  // namespace
}  // namespace g2p
