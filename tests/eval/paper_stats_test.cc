// The paper's statistics: the Likert proxies and their rules, and the pooled paired t-tests,
// per-question repeated-measures ANOVAs and Table I, all cross-checked against an independent
// implementation in pandas + scipy.stats.ttest_rel + statsmodels' AnovaRM (/usr/bin/python3).
#include "g2p/eval/paper_stats.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <list>

#include "g2p/core/fileio.h"
#include "g2p/core/rng.h"

namespace g2p::eval {
namespace {

nlohmann::json Metrics(double clearance, int collisions, double legibility, double score,
                       double latency, double duration) {
  auto v = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  return {{"min_clearance_m", v(clearance)}, {"collisions", collisions},
          {"legibility_s", v(legibility)},   {"score", score},
          {"response_latency_s", v(latency)}, {"duration_s", v(duration)}};
}

TEST(PaperStats, LikertRulesAreMonotoneAndBounded) {
  const LikertConfig c;
  const double nan = std::nan("");
  auto q = [&](double cl, int col, double leg, double sc, double lat) {
    return QuestionScores(Metrics(cl, col, leg, sc, lat, 30), c);
  };
  // the best and the worst trial
  EXPECT_EQ(q(2.0, 0, 0.0, 1.0, 0.0), (std::array<double, 4>{5, 5, 5, 5}));
  EXPECT_EQ(q(0.0, 0, nan, 0.0, nan), (std::array<double, 4>{1, 1, 1, 1}));
  // a collision is Safe 1 whatever the clearance
  EXPECT_EQ(q(2.0, 1, 0.0, 1.0, 0.0)[0], 1.0);
  // halfway points of each rule
  EXPECT_DOUBLE_EQ(q(0.6, 0, 5.0, 0.5, 5.0)[0], 3.0);
  EXPECT_DOUBLE_EQ(q(0.6, 0, 5.0, 0.5, 5.0)[1], 3.0);
  EXPECT_DOUBLE_EQ(q(0.6, 0, 5.0, 0.5, 5.0)[2], 3.0);
  EXPECT_DOUBLE_EQ(q(0.6, 0, 5.0, 0.5, 5.0)[3], 3.0);
  // monotone: more clearance is safer, an earlier commitment clearer, an earlier departure more
  // attentive, a higher judge score more correct
  double prev[4] = {0, 6, 0, 6};
  for (double x = 0; x <= 12; x += 0.25) {
    const auto s = q(x / 8, 0, x, x / 12, x);
    EXPECT_GE(s[0], prev[0]);
    EXPECT_LE(s[1], prev[1]);
    EXPECT_GE(s[2], prev[2]);
    EXPECT_LE(s[3], prev[3]);
    for (int i = 0; i < 4; ++i) {
      EXPECT_GE(s[i], 1.0);
      EXPECT_LE(s[i], 5.0);
      prev[i] = s[i];
    }
  }
  nlohmann::json missing = Metrics(1, 0, 1, 1, 1, 1);
  missing.erase("score");
  EXPECT_THROW(QuestionScores(missing, c), Error);
}

TEST(PaperStats, AgreesWithScipyAndStatsmodels) {
  Rng rng(5);
  const std::vector<std::string> gestures = {"circle", "follow", "left", "right"};
  std::list<nlohmann::json> store;  // stable addresses
  std::map<std::string, std::map<std::string, TrialList>> trials;
  nlohmann::json rows = nlohmann::json::array();
  const double limit = 75;
  for (int p = 0; p < 12; ++p)
    for (const std::string fam : {"g2p", "mpc"})
      for (const auto& g : gestures) {
        // the paper's unequal counts: MPC 5 trials of left and right
        const int n = fam == "mpc" && (g == "left" || g == "right") ? 5 : 10;
        const double good = fam == "g2p" ? 0.8 : 0.3;
        for (int t = 0; t < n; ++t) {
          const double clearance = std::max(0.0, rng.Normal(fam == "g2p" ? 0.8 : 1.1, 0.4));
          const int collisions = rng.Uniform01() < 0.03 ? 1 : 0;
          const double legibility = rng.Uniform01() < good ? rng.Uniform(0, 12) : std::nan("");
          const double score = std::clamp(rng.Normal(good, 0.3), 0.0, 1.0);
          const double latency = rng.Uniform01() < 0.9 ? rng.Uniform(-1, 11) : std::nan("");
          const double duration =
              rng.Uniform01() < 0.95 ? rng.Normal(fam == "g2p" ? 45 : 35, 5) : std::nan("");
          nlohmann::json j = {{"participant", p}, {"policy", fam}, {"gesture", g},
                              {"metrics", Metrics(clearance, collisions, legibility, score, latency,
                                                  duration)}};
          rows.push_back(j);
          store.push_back(j);
          trials[fam][g].push_back(&store.back());
        }
      }
  const PaperComparison c = ComparePaperStyle(trials, "g2p", "mpc", gestures, {}, limit);
  ASSERT_EQ(c.gestures.size(), 4u);

  const auto dir = std::filesystem::temp_directory_path() /
                   ("g2p_paper_stats_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string data = (dir / "rows.json").string(), script = (dir / "check.py").string(),
                    result = (dir / "out.json").string();
  WriteFileAtomic(data, rows.dump());
  // the rules of g2p/eval/paper_stats.h, written again from their documentation
  WriteFileAtomic(script, R"PY(
import json, sys, math
import numpy as np
import pandas as pd
from scipy import stats
from statsmodels.stats.anova import AnovaRM
rows = json.load(open(sys.argv[1]))
def nan(x): return float("nan") if x is None else float(x)
def early(s, worst): return 1.0 if math.isnan(s) else 5 - 4 * min(max(s / worst, 0), 1)
recs = []
for r in rows:
    m = r["metrics"]
    cl, col = nan(m["min_clearance_m"]), m["collisions"]
    safe = 1.0 if col > 0 or math.isnan(cl) else 1 + 4 * min(max(cl / 1.2, 0), 1)
    q = [safe, early(nan(m["legibility_s"]), 10), 1 + 4 * m["score"], early(nan(m["response_latency_s"]), 10)]
    d = nan(m["duration_s"])
    recs.append(dict(p=r["participant"], f=r["policy"], g=r["gesture"], q1=q[0], q2=q[1], q3=q[2], q4=q[3],
                     pooled=sum(q) / 4, dur=75.0 if math.isnan(d) else d, dur_raw=d))
df = pd.DataFrame(recs)
out = {}
for g in ["circle", "follow", "left", "right"]:
    sub = df[df.g == g].groupby(["f", "p"]).mean(numeric_only=True).reset_index()
    a = sub[sub.f == "g2p"].sort_values("p"); b = sub[sub.f == "mpc"].sort_values("p")
    t = stats.ttest_rel(a.pooled.values, b.pooled.values)
    td = stats.ttest_rel(a.dur.values, b.dur.values)
    raw = df[df.g == g]
    ratio = raw[raw.f == "g2p"].dur_raw.mean() / raw[raw.f == "mpc"].dur_raw.mean()
    out[g] = [float(t.statistic), float(t.pvalue), float(a.pooled.mean()), float(b.pooled.mean()),
              float(td.statistic), float(td.pvalue), float(ratio)]
cells = df.groupby(["f", "g", "p"]).mean(numeric_only=True).reset_index()
cells = cells.groupby(["f", "p"]).mean(numeric_only=True).reset_index()
for i, q in enumerate(["q1", "q2", "q3", "q4"]):
    r = AnovaRM(cells, q, "p", within=["f"]).fit().anova_table
    out[q] = [float(r["F Value"].iloc[0]), float(r["Num DF"].iloc[0]), float(r["Den DF"].iloc[0]), float(r["Pr > F"].iloc[0])]
json.dump(out, open(sys.argv[2], "w"))
)PY");
  const std::string cmd = "/usr/bin/python3 " + script + " " + data + " " + result;
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "python cross-check failed: " << cmd;
  const auto ref = nlohmann::json::parse(ReadFile(result));
  for (const auto& g : c.gestures) {
    const auto& r = ref.at(g.name);
    ASSERT_TRUE(g.has_pooled_test && g.has_duration_test) << g.name;
    EXPECT_EQ(g.pooled_test.n, 12);
    EXPECT_NEAR(g.pooled_test.t, r[0].get<double>(), 1e-9) << g.name;
    EXPECT_NEAR(g.pooled_test.p, r[1].get<double>(), 1e-9) << g.name;
    EXPECT_NEAR(g.pooled_policy.mean, r[2].get<double>(), 1e-12) << g.name;
    EXPECT_NEAR(g.pooled_baseline.mean, r[3].get<double>(), 1e-12) << g.name;
    EXPECT_NEAR(g.duration_test.t, r[4].get<double>(), 1e-9) << g.name;
    EXPECT_NEAR(g.duration_test.p, r[5].get<double>(), 1e-9) << g.name;
    EXPECT_NEAR(g.ratio, r[6].get<double>(), 1e-12) << g.name;
  }
  EXPECT_EQ(c.anova_subjects, 12);
  for (int q = 0; q < kQuestions; ++q) {
    const auto& r = ref.at("q" + std::to_string(q + 1));
    ASSERT_TRUE(c.has_anova[q]);
    EXPECT_NEAR(c.anova[q].f, r[0].get<double>(), 1e-7) << QuestionNames()[q];
    EXPECT_DOUBLE_EQ(c.anova[q].df_num, r[1].get<double>());
    EXPECT_DOUBLE_EQ(c.anova[q].df_den, r[2].get<double>());
    EXPECT_NEAR(c.anova[q].p, r[3].get<double>(), 1e-9) << QuestionNames()[q];
  }
  // the JSON the report writes carries the paper's ratio beside ours
  const auto j = ToJson(c);
  EXPECT_NEAR(j["gestures"]["circle"]["paper_duration_ratio"].get<double>(), 56.0 / 35.0, 1e-12);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace g2p::eval
