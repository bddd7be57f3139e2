#include "g2p/eval/stats.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "g2p/core/error.h"
#include "g2p/core/fileio.h"
#include "g2p/core/rng.h"

namespace g2p::eval {
namespace {

TEST(Stats, SummaryOfKnownNumbers) {
  const Summary s = Summarize({2, 4, 4, 4, 5, 5, 7, 9});
  EXPECT_EQ(s.n, 8);
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_NEAR(s.sd, 2.138089935299395, 1e-12);
  EXPECT_NEAR(s.se, 2.138089935299395 / std::sqrt(8.0), 1e-12);
}

TEST(Stats, PairedTTestTextbookCase) {
  // differences 1, 2, 3, 4, 5: mean 3, sd sqrt(2.5), t = 3 / (sqrt(2.5)/sqrt(5)) = 4.2426
  const auto r = PairedTTest({2, 4, 6, 8, 10}, {1, 2, 3, 4, 5});
  EXPECT_NEAR(r.t, 4.242640687119285, 1e-12);
  EXPECT_DOUBLE_EQ(r.df, 4);
  EXPECT_NEAR(r.p, 0.013236, 1e-5);
  EXPECT_THROW(PairedTTest({1, 2}, {1}), Error);
  EXPECT_EQ(PairedTTest({1, 2, 3}, {1, 2, 3}).p, 1.0);
  EXPECT_EQ(PairedTTest({2, 3, 4}, {1, 2, 3}).p, 0.0);
}

TEST(Stats, TwoConditionAnovaEqualsSquaredT) {
  Rng rng(3);
  std::vector<double> a, b;
  std::vector<std::vector<double>> y;
  for (int s = 0; s < 12; ++s) {
    a.push_back(rng.Normal(3, 1));
    b.push_back(rng.Normal(2.5, 1));
    y.push_back({a.back(), b.back()});
  }
  const auto t = PairedTTest(a, b);
  const auto f = RepeatedMeasuresAnova(y);
  EXPECT_NEAR(f.f, t.t * t.t, 1e-9);
  EXPECT_NEAR(f.p, t.p, 1e-9);
  EXPECT_DOUBLE_EQ(f.df_den, 11);
}

// The same numbers through scipy.stats.ttest_rel and statsmodels' AnovaRM (/usr/bin/python3).
TEST(Stats, AgreesWithScipyAndStatsmodels) {
  Rng rng(17);
  const int n = 12, A = 2, B = 4;
  std::vector<std::vector<std::vector<double>>> y(n, std::vector<std::vector<double>>(A, std::vector<double>(B)));
  nlohmann::json rows = nlohmann::json::array();
  for (int s = 0; s < n; ++s) {
    const double subject = rng.Normal(0, 0.7);
    for (int a = 0; a < A; ++a)
      for (int b = 0; b < B; ++b) {
        y[s][a][b] = 3 + subject + 0.6 * a + 0.2 * b * a + rng.Normal(0, 0.5);
        rows.push_back({{"s", s}, {"a", a}, {"b", b}, {"y", y[s][a][b]}});
      }
  }
  const auto dir = std::filesystem::temp_directory_path() / "g2p_stats_test";
  std::filesystem::create_directories(dir);
  const std::string data = (dir / "rows.json").string(), script = (dir / "check.py").string(),
                    result = (dir / "out.json").string();
  WriteFileAtomic(data, rows.dump());
  WriteFileAtomic(script, R"PY(
import json, sys
import pandas as pd
from scipy import stats
from statsmodels.stats.anova import AnovaRM
rows = pd.DataFrame(json.load(open(sys.argv[1])))
out = {}
for b in sorted(rows.b.unique()):
    sub = rows[rows.b == b].sort_values("s")
    t = stats.ttest_rel(sub[sub.a == 1].y.values, sub[sub.a == 0].y.values)
    out["t%d" % b] = [float(t.statistic), float(t.pvalue)]
one = rows[rows.b == 0]
r1 = AnovaRM(one, "y", "s", within=["a"]).fit().anova_table
out["one"] = [float(r1["F Value"].iloc[0]), float(r1["Pr > F"].iloc[0])]
r2 = AnovaRM(rows, "y", "s", within=["a", "b"]).fit().anova_table
out["two"] = [[float(r2["F Value"].iloc[i]), float(r2["Num DF"].iloc[i]), float(r2["Den DF"].iloc[i]), float(r2["Pr > F"].iloc[i])] for i in range(3)]
json.dump(out, open(sys.argv[2], "w"))
)PY");
  const std::string cmd = "/usr/bin/python3 " + script + " " + data + " " + result;
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "python cross-check failed: " << cmd;
  const auto ref = nlohmann::json::parse(ReadFile(result));
  for (int b = 0; b < B; ++b) {
    std::vector<double> x1, x0;
    for (int s = 0; s < n; ++s) x1.push_back(y[s][1][b]), x0.push_back(y[s][0][b]);
    const auto t = PairedTTest(x1, x0);
    EXPECT_NEAR(t.t, ref["t" + std::to_string(b)][0].get<double>(), 1e-9);
    EXPECT_NEAR(t.p, ref["t" + std::to_string(b)][1].get<double>(), 1e-9);
  }
  std::vector<std::vector<double>> one(n);
  for (int s = 0; s < n; ++s) one[s] = {y[s][0][0], y[s][1][0]};
  const auto f1 = RepeatedMeasuresAnova(one, "a");
  EXPECT_NEAR(f1.f, ref["one"][0].get<double>(), 1e-8);
  EXPECT_NEAR(f1.p, ref["one"][1].get<double>(), 1e-9);
  const auto f2 = RepeatedMeasuresAnova2(y, "a", "b");
  ASSERT_EQ(f2.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(f2[i].f, ref["two"][i][0].get<double>(), 1e-8) << f2[i].name;
    EXPECT_DOUBLE_EQ(f2[i].df_num, ref["two"][i][1].get<double>()) << f2[i].name;
    EXPECT_DOUBLE_EQ(f2[i].df_den, ref["two"][i][2].get<double>()) << f2[i].name;
    EXPECT_NEAR(f2[i].p, ref["two"][i][3].get<double>(), 1e-9) << f2[i].name;
  }
}

}  // namespace
}  // namespace g2p::eval
