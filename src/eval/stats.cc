#include "g2p/eval/stats.h"

#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <limits>

#include "g2p/core/error.h"

namespace g2p::eval {
namespace {

double UpperF(double f, double d1, double d2) {
  if (!std::isfinite(f)) return f > 0 ? 0.0 : 1.0;
  if (f <= 0) return 1.0;
  return boost::math::cdf(boost::math::complement(boost::math::fisher_f(d1, d2), f));
}

void RequireFinite(double v, size_t s, size_t c) {
  Require(std::isfinite(v), "anova: value for subject {} condition {} is not finite", s, c);
}

}  // namespace

Summary Summarize(const std::vector<double>& x) {
  Summary s;
  double sum = 0;
  for (double v : x)
    if (std::isfinite(v)) sum += v, ++s.n;
  if (s.n == 0) {
    s.mean = s.sd = s.se = std::numeric_limits<double>::quiet_NaN();
    return s;
  }
  s.mean = sum / s.n;
  if (s.n > 1) {
    double ss = 0;
    for (double v : x)
      if (std::isfinite(v)) ss += (v - s.mean) * (v - s.mean);
    s.sd = std::sqrt(ss / (s.n - 1));
    s.se = s.sd / std::sqrt(static_cast<double>(s.n));
  }
  return s;
}

TTestResult PairedTTest(const std::vector<double>& a, const std::vector<double>& b) {
  Require(a.size() == b.size(), "paired t-test: {} values against {}", a.size(), b.size());
  Require(a.size() >= 2, "paired t-test needs at least 2 pairs, got {}", a.size());
  std::vector<double> d(a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    Require(std::isfinite(a[i]) && std::isfinite(b[i]), "paired t-test: pair {} is not finite", i);
    d[i] = a[i] - b[i];
  }
  const Summary s = Summarize(d);
  TTestResult r;
  r.n = s.n;
  r.mean_diff = s.mean;
  r.df = s.n - 1;
  if (s.se == 0.0) {
    // every difference identical: no spread to test against
    r.t = s.mean == 0.0 ? 0.0 : std::copysign(std::numeric_limits<double>::infinity(), s.mean);
    r.p = s.mean == 0.0 ? 1.0 : 0.0;
    return r;
  }
  r.t = s.mean / s.se;
  const boost::math::students_t dist(r.df);
  r.p = 2.0 * boost::math::cdf(boost::math::complement(dist, std::abs(r.t)));
  return r;
}

AnovaEffect RepeatedMeasuresAnova(const std::vector<std::vector<double>>& y,
                                  const std::string& name) {
  const size_t n = y.size();
  Require(n >= 2, "anova needs at least 2 subjects, got {}", n);
  const size_t k = y[0].size();
  Require(k >= 2, "anova needs at least 2 conditions, got {}", k);
  // grand, subject and condition means
  double grand = 0;
  std::vector<double> subj(n, 0), cond(k, 0);
  for (size_t s = 0; s < n; ++s) {
    Require(y[s].size() == k, "anova: subject {} has {} conditions, expected {}", s, y[s].size(), k);
    for (size_t c = 0; c < k; ++c) {
      RequireFinite(y[s][c], s, c);
      grand += y[s][c];
      subj[s] += y[s][c] / k;
      cond[c] += y[s][c] / n;
    }
  }
  grand /= double(n * k);
  // sums of squares: conditions, and the subject x condition residual as the error term
  double ss_cond = 0, ss_err = 0;
  for (size_t c = 0; c < k; ++c) ss_cond += n * (cond[c] - grand) * (cond[c] - grand);
  for (size_t s = 0; s < n; ++s)
    for (size_t c = 0; c < k; ++c) {
      const double e = y[s][c] - subj[s] - cond[c] + grand;
      ss_err += e * e;
    }
  AnovaEffect r;
  r.name = name;
  r.df_num = double(k - 1);
  r.df_den = double((k - 1) * (n - 1));
  const double ms_err = ss_err / r.df_den;
  r.f = ms_err > 0 ? (ss_cond / r.df_num) / ms_err
                   : (ss_cond > 0 ? std::numeric_limits<double>::infinity() : 0.0);
  r.p = UpperF(r.f, r.df_num, r.df_den);
  return r;
}

std::vector<AnovaEffect> RepeatedMeasuresAnova2(
    const std::vector<std::vector<std::vector<double>>>& y, const std::string& name_a,
    const std::string& name_b) {
  const size_t n = y.size();
  Require(n >= 2, "anova needs at least 2 subjects, got {}", n);
  const size_t A = y[0].size();
  Require(A >= 2 && y[0][0].size() >= 2, "two-way anova needs at least 2 levels per factor");
  const size_t B = y[0][0].size();
  // cell and marginal means
  double grand = 0;
  std::vector<double> ms(n, 0), ma(A, 0), mb(B, 0);
  std::vector<std::vector<double>> msa(n, std::vector<double>(A, 0)),
      msb(n, std::vector<double>(B, 0)), mab(A, std::vector<double>(B, 0));
  for (size_t s = 0; s < n; ++s) {
    Require(y[s].size() == A, "anova: subject {} has {} levels of {}, expected {}", s, y[s].size(),
            name_a, A);
    for (size_t a = 0; a < A; ++a) {
      Require(y[s][a].size() == B, "anova: subject {} has {} levels of {}, expected {}", s,
              y[s][a].size(), name_b, B);
      for (size_t b = 0; b < B; ++b) {
        const double v = y[s][a][b];
        RequireFinite(v, s, a * B + b);
        grand += v;
        ms[s] += v / (A * B);
        ma[a] += v / (n * B);
        mb[b] += v / (n * A);
        msa[s][a] += v / B;
        msb[s][b] += v / A;
        mab[a][b] += v / n;
      }
    }
  }
  grand /= double(n * A * B);
  double ss_a = 0, ss_b = 0, ss_ab = 0, ss_as = 0, ss_bs = 0, ss_abs = 0;
  for (size_t a = 0; a < A; ++a) ss_a += n * B * (ma[a] - grand) * (ma[a] - grand);
  for (size_t b = 0; b < B; ++b) ss_b += n * A * (mb[b] - grand) * (mb[b] - grand);
  for (size_t a = 0; a < A; ++a)
    for (size_t b = 0; b < B; ++b) {
      const double e = mab[a][b] - ma[a] - mb[b] + grand;
      ss_ab += n * e * e;
    }
  for (size_t s = 0; s < n; ++s) {
    for (size_t a = 0; a < A; ++a) {
      const double e = msa[s][a] - ma[a] - ms[s] + grand;
      ss_as += B * e * e;
    }
    for (size_t b = 0; b < B; ++b) {
      const double e = msb[s][b] - mb[b] - ms[s] + grand;
      ss_bs += A * e * e;
    }
    for (size_t a = 0; a < A; ++a)
      for (size_t b = 0; b < B; ++b) {
        const double e = y[s][a][b] - mab[a][b] - msa[s][a] - msb[s][b] + ma[a] + mb[b] + ms[s] -
                         grand;
        ss_abs += e * e;
      }
  }
  auto effect = [](std::string name, double ss, double df, double ss_e, double df_e) {
    AnovaEffect r;
    r.name = std::move(name);
    r.df_num = df;
    r.df_den = df_e;
    const double mse = ss_e / df_e;
    r.f = mse > 0 ? (ss / df) / mse : (ss > 0 ? std::numeric_limits<double>::infinity() : 0.0);
    r.p = UpperF(r.f, df, df_e);
    return r;
  };
  const double dn = double(n - 1), da = double(A - 1), db = double(B - 1);
  return {effect(name_a, ss_a, da, ss_as, da * dn), effect(name_b, ss_b, db, ss_bs, db * dn),
          effect(name_a + ":" + name_b, ss_ab, da * db, ss_abs, da * db * dn)};
}

}  // namespace g2p::eval
