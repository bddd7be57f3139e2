#pragma once
/// Statistics of the study (paper section V): means and standard errors, paired t-tests and
/// repeated-measures ANOVA, with p-values from Boost.Math's t and F distributions.
///
/// Subjects are the study participants; a measurement per subject and condition is that
/// participant's mean of a metric over their trials in the condition (so trials are averaged
/// before testing, as the paper grouped ratings by participant). NaN entries are not allowed:
/// the functions throw g2p::Error naming the offending subject and condition.

#include <string>
#include <vector>

namespace g2p::eval {

struct Summary {
  int n = 0;
  double mean = 0.0;
  double sd = 0.0;  // sample standard deviation (n - 1)
  double se = 0.0;  // sd / sqrt(n)
};
/// Mean, sample SD and standard error of the finite values in `x` (NaNs are skipped).
Summary Summarize(const std::vector<double>& x);

struct TTestResult {
  int n = 0;            // pairs
  double mean_diff = 0;  // mean of a - b
  double t = 0;
  double df = 0;
  double p = 1;  // two-sided
};
/// Paired two-sided t-test of a against b (a[i], b[i] from the same subject). When every
/// difference is identical the statistic is undefined: t = 0 and p = 1 if the differences are
/// all zero, t = +/-inf and p = 0 otherwise. Throws when sizes differ or n < 2.
TTestResult PairedTTest(const std::vector<double>& a, const std::vector<double>& b);

struct AnovaEffect {
  std::string name;
  double f = 0;
  double df_num = 0, df_den = 0;
  double p = 1;
};
/// One-way repeated-measures ANOVA. y[s][c]: subject s, condition c (all subjects have all
/// conditions). Returns the condition effect (sphericity assumed, as statsmodels' AnovaRM).
AnovaEffect RepeatedMeasuresAnova(const std::vector<std::vector<double>>& y,
                                  const std::string& name = "condition");

/// Two-way repeated-measures ANOVA, both factors within subjects. y[s][a][b].
/// Returns {A, B, A:B} effects, each tested against its own subject interaction error term
/// (as statsmodels' AnovaRM with two within factors).
std::vector<AnovaEffect> RepeatedMeasuresAnova2(
    const std::vector<std::vector<std::vector<double>>>& y, const std::string& name_a,
    const std::string& name_b);

}  // namespace g2p::eval
