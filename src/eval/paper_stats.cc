#include "g2p/eval/paper_stats.h"

#include <algorithm>
#include <cmath>

#include "g2p/core/error.h"

namespace g2p::eval {
namespace {

double MetricOf(const nlohmann::json& metrics, const char* name) {
  Require(metrics.contains(name), "paper statistics: trial metrics lack '{}'", name);
  const auto& v = metrics.at(name);
  return v.is_null() ? std::nan("") : v.get<double>();
}

// 5 at zero, 1 at `worst` and beyond (and when the event never happened)
double EarlierIsBetter(double seconds, double worst) {
  if (!std::isfinite(seconds)) return 1.0;
  return 5.0 - 4.0 * std::clamp(seconds / worst, 0.0, 1.0);
}

Summary SummarizeMap(const std::map<int, double>& m) {
  std::vector<double> v;
  for (const auto& [p, x] : m) v.push_back(x);
  return Summarize(v);
}

// paired over the participants both maps have; nullopt when fewer than 2
bool Paired(const std::map<int, double>& a, const std::map<int, double>& b, TTestResult* out) {
  std::vector<double> x, y;
  for (const auto& [p, v] : a)
    if (b.count(p)) x.push_back(v), y.push_back(b.at(p));
  if (x.size() < 2) return false;
  *out = PairedTTest(x, y);
  return true;
}

const TrialList* Find(const std::map<std::string, std::map<std::string, TrialList>>& trials,
                      const std::string& family, const std::string& gesture) {
  const auto f = trials.find(family);
  if (f == trials.end()) return nullptr;
  const auto g = f->second.find(gesture);
  return g == f->second.end() || g->second.empty() ? nullptr : &g->second;
}

double MeanDuration(const TrialList& trials) {
  std::vector<double> v;
  for (const auto* t : trials) v.push_back(MetricOf(t->at("metrics"), "duration_s"));
  const Summary s = Summarize(v);
  return s.n > 0 ? s.mean : std::nan("");
}

nlohmann::ordered_json Num(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}
nlohmann::ordered_json ToJson(const Summary& s) {
  return {{"mean", Num(s.mean)}, {"se", Num(s.se)}, {"n", s.n}};
}
nlohmann::ordered_json ToJson(const TTestResult& t) {
  return {{"n", t.n}, {"mean_diff", Num(t.mean_diff)}, {"t", Num(t.t)}, {"df", t.df}, {"p", Num(t.p)}};
}

}  // namespace

std::map<int, double> ParticipantMeans(const TrialList& trials,
                                       const std::function<double(const nlohmann::json&)>& value) {
  std::map<int, std::pair<double, int>> acc;
  for (const auto* t : trials) {
    const double v = value(*t);
    if (!std::isfinite(v)) continue;
    auto& a = acc[t->at("participant").get<int>()];
    a.first += v;
    a.second += 1;
  }
  std::map<int, double> out;
  for (const auto& [p, a] : acc) out[p] = a.first / a.second;
  return out;
}

void LikertConfig::Validate() const {
  Require(safe_full_m > 0 && std::isfinite(safe_full_m), "safe_full_m must be > 0, got {}",
          safe_full_m);
  Require(clarity_worst_s > 0 && std::isfinite(clarity_worst_s),
          "clarity_worst_s must be > 0, got {}", clarity_worst_s);
  Require(trust_worst_s > 0 && std::isfinite(trust_worst_s), "trust_worst_s must be > 0, got {}",
          trust_worst_s);
}

const std::array<std::string, kQuestions>& QuestionNames() {
  static const std::array<std::string, kQuestions> names = {"Safe", "Clarity", "Correct", "Trust"};
  return names;
}

std::array<double, kQuestions> QuestionScores(const nlohmann::json& metrics,
                                              const LikertConfig& config) {
  const double clearance = MetricOf(metrics, "min_clearance_m");
  const double collisions = MetricOf(metrics, "collisions");
  double safe = 1.0;
  if (!(collisions > 0) && std::isfinite(clearance))
    safe = 1.0 + 4.0 * std::clamp(clearance / config.safe_full_m, 0.0, 1.0);
  const double score = MetricOf(metrics, "score");
  const double correct = 1.0 + 4.0 * std::clamp(std::isfinite(score) ? score : 0.0, 0.0, 1.0);
  return {safe, EarlierIsBetter(MetricOf(metrics, "legibility_s"), config.clarity_worst_s),
          correct, EarlierIsBetter(MetricOf(metrics, "response_latency_s"), config.trust_worst_s)};
}

PaperComparison ComparePaperStyle(
    const std::map<std::string, std::map<std::string, TrialList>>& trials,
    const std::string& policy, const std::string& baseline, const std::vector<std::string>& gestures,
    const LikertConfig& likert, double limit_s) {
  PaperComparison out;
  out.policy = policy;
  out.baseline = baseline;
  auto question = [&](int q) {
    return [&likert, q](const nlohmann::json& t) { return QuestionScores(t.at("metrics"), likert)[q]; };
  };
  auto pooled = [&](const nlohmann::json& t) {
    const auto s = QuestionScores(t.at("metrics"), likert);
    return (s[0] + s[1] + s[2] + s[3]) / kQuestions;
  };
  auto duration = [limit_s](const nlohmann::json& t) {
    const double d = MetricOf(t.at("metrics"), "duration_s");
    return std::isfinite(d) ? d : limit_s;
  };
  // per question: participant -> per-gesture means, averaged over the gestures afterwards
  std::array<std::map<int, std::map<std::string, std::array<double, 2>>>, kQuestions> cells;
  std::vector<std::string> used;
  for (const auto& g : gestures) {
    const TrialList* a = Find(trials, policy, g);
    const TrialList* b = Find(trials, baseline, g);
    if (!a || !b) continue;
    used.push_back(g);
    PaperComparison::Gesture r;
    r.name = g;
    // pooled per participant: the mean of the four questions' participant means (the questions
    // are defined for every trial, so this equals the participant mean of the pooled score)
    const auto pa = ParticipantMeans(*a, pooled), pb = ParticipantMeans(*b, pooled);
    r.pooled_policy = SummarizeMap(pa);
    r.pooled_baseline = SummarizeMap(pb);
    r.has_pooled_test = Paired(pa, pb, &r.pooled_test);
    for (int q = 0; q < kQuestions; ++q) {
      const auto qa = ParticipantMeans(*a, question(q)), qb = ParticipantMeans(*b, question(q));
      r.q_policy[q] = SummarizeMap(qa);
      r.q_baseline[q] = SummarizeMap(qb);
      for (const auto& [p, v] : qa)
        if (qb.count(p)) cells[q][p][g] = {v, qb.at(p)};
    }
    r.duration_policy = MeanDuration(*a);
    r.duration_baseline = MeanDuration(*b);
    r.ratio = r.duration_baseline > 0 ? r.duration_policy / r.duration_baseline : std::nan("");
    r.has_duration_test =
        Paired(ParticipantMeans(*a, duration), ParticipantMeans(*b, duration), &r.duration_test);
    out.gestures.push_back(r);
  }
  for (int q = 0; q < kQuestions; ++q) {
    std::vector<std::vector<double>> y;  // participants with every used gesture in both policies
    for (const auto& [p, by_gesture] : cells[q]) {
      if (by_gesture.size() != used.size()) continue;
      double sa = 0, sb = 0;
      for (const auto& [g, ab] : by_gesture) sa += ab[0], sb += ab[1];
      y.push_back({sa / used.size(), sb / used.size()});
    }
    out.anova_subjects = static_cast<int>(y.size());
    if (y.size() < 2) continue;
    out.anova[q] = RepeatedMeasuresAnova(y, "policy");
    out.has_anova[q] = true;
  }
  return out;
}

nlohmann::ordered_json ToJson(const PaperComparison& c) {
  nlohmann::ordered_json j;
  j["policy"] = c.policy;
  j["baseline"] = c.baseline;
  nlohmann::ordered_json gestures = nlohmann::ordered_json::object();
  for (const auto& g : c.gestures) {
    nlohmann::ordered_json r;
    r["pooled_q1_4"] = {{c.policy, ToJson(g.pooled_policy)}, {c.baseline, ToJson(g.pooled_baseline)}};
    if (g.has_pooled_test) r["pooled_paired_t"] = ToJson(g.pooled_test);
    nlohmann::ordered_json qs = nlohmann::ordered_json::object();
    for (int q = 0; q < kQuestions; ++q)
      qs[QuestionNames()[q]] = {{c.policy, ToJson(g.q_policy[q])}, {c.baseline, ToJson(g.q_baseline[q])}};
    r["questions"] = qs;
    const auto paper = PaperTableIDurations().find(g.name);
    r["duration_s"] = {{c.policy, Num(g.duration_policy)}, {c.baseline, Num(g.duration_baseline)}};
    r["duration_ratio"] = Num(g.ratio);
    if (paper != PaperTableIDurations().end())
      r["paper_duration_ratio"] = paper->second[0] / paper->second[1];
    if (g.has_duration_test) r["duration_paired_t"] = ToJson(g.duration_test);
    gestures[g.name] = r;
  }
  j["gestures"] = gestures;
  nlohmann::ordered_json anova = nlohmann::ordered_json::object();
  for (int q = 0; q < kQuestions; ++q) {
    if (!c.has_anova[q]) continue;
    const auto& e = c.anova[q];
    anova[QuestionNames()[q]] = {{"F", Num(e.f)}, {"df_num", e.df_num}, {"df_den", e.df_den},
                                 {"p", Num(e.p)}};
  }
  j["anova_per_question"] = anova;
  j["anova_subjects"] = c.anova_subjects;
  return j;
}

}  // namespace g2p::eval
