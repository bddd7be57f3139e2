// The study report: summary.json, README.md, index.html and the figures (paper Fig. 7-10,
// Table I) from the finished trials.

#include <algorithm>
#include <functional>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include <fmt/format.h>

#include "g2p/core/error.h"
#include "g2p/core/fileio.h"
#include "g2p/eval/figures.h"
#include "g2p/eval/paper_stats.h"
#include "g2p/eval/policies.h"
#include "g2p/eval/stats.h"
#include "g2p/eval/study.h"
#include "g2p/eval/trace.h"
#include "g2p/policy/episode.h"
#include "g2p/sim/figures.h"

namespace g2p::eval {
namespace fs = std::filesystem;
namespace {

// the studied cases in table order (g2p/core/gesture.h): the paper's four gestures and none
const std::vector<std::string>& kGestureNames = StudyGestureNames();
// the paper's four: its Table I, Fig. 7-8 and the ANOVAs compare these
const std::vector<std::string>& kPaperGestures = PaperGestureNames();
// the confusion matrix's columns: every answer judge::AnswerOf gives
const std::vector<std::string> kAnswers(judge::AnswerNames().begin(), judge::AnswerNames().end());
// metrics where "never" is censored at the episode time limit in participant means
const std::set<std::string> kCensored = {"legibility_s", "response_latency_s", "duration_s"};

double Value(const nlohmann::json& trial, const std::string& metric) {
  const auto& v = trial.at("metrics").at(metric);
  return v.is_null() ? std::nan("") : v.get<double>();
}

// A table rendered both as Markdown and as HTML.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::string Markdown() const {
    std::string s = "|";
    for (const auto& h : header) s += " " + h + " |";
    s += "\n|";
    for (size_t i = 0; i < header.size(); ++i) s += i == 0 ? "---|" : "---:|";
    s += "\n";
    for (const auto& r : rows) {
      s += "|";
      for (const auto& c : r) s += " " + c + " |";
      s += "\n";
    }
    return s;
  }
  std::string Html() const {
    std::string s = "<table><tr>";
    for (const auto& h : header) s += "<th>" + h + "</th>";
    s += "</tr>\n";
    for (const auto& r : rows) {
      s += "<tr>";
      for (const auto& c : r) s += "<td>" + c + "</td>";
      s += "</tr>\n";
    }
    return s + "</table>\n";
  }
};

std::string Num(double v, int digits = 2) {
  return std::isfinite(v) ? fmt::format("{:.{}f}", v, digits) : "–";
}
std::string PValue(double p) {
  if (!std::isfinite(p)) return "–";
  if (p < 0.001) return "<.001";
  return fmt::format("{:.3f}", p);
}
std::string MeanSe(const Summary& s, int digits = 2) {
  if (s.n == 0) return "–";
  return fmt::format("{} ± {}", Num(s.mean, digits), Num(s.se, digits));
}

struct Data {
  // family -> gesture -> trials
  std::map<std::string, std::map<std::string, std::vector<const nlohmann::json*>>> trials;
  std::vector<std::string> families;
};

// participant -> mean of a metric over that participant's trials (censored values at `limit`)
std::map<int, double> ParticipantMeans(const std::vector<const nlohmann::json*>& trials,
                                       const std::string& metric, double limit) {
  const bool censored = kCensored.count(metric) > 0;
  return eval::ParticipantMeans(trials, [&](const nlohmann::json& t) {
    const double v = Value(t, metric);
    return std::isfinite(v) || !censored ? v : limit;
  });
}

std::optional<TTestResult> PairedVsMpc(const Data& d, const std::string& family,
                                       const std::string& gesture, const std::string& metric,
                                       double limit) {
  auto fi = d.trials.find(family), mi = d.trials.find("mpc");
  if (fi == d.trials.end() || mi == d.trials.end()) return std::nullopt;
  auto fg = fi->second.find(gesture), mg = mi->second.find(gesture);
  if (fg == fi->second.end() || mg == mi->second.end()) return std::nullopt;
  const auto a = ParticipantMeans(fg->second, metric, limit);
  const auto b = ParticipantMeans(mg->second, metric, limit);
  std::vector<double> x, y;
  for (const auto& [p, v] : a)
    if (b.count(p)) x.push_back(v), y.push_back(b.at(p));
  if (x.size() < 2) return std::nullopt;
  return PairedTTest(x, y);
}

// Fig. 9: one panel per gesture (columns) and policy (rows), every trial's path coloured by
// its verdict (green answered, red not)
void TrajectoryFigure(const Data& d, const sim::SceneLayout& layout, const std::string& path) {
  const int pw = 330, ph = 260, cols = static_cast<int>(kGestureNames.size());
  const int rows = static_cast<int>(d.families.size());
  Canvas c(cols * pw, rows * ph + 30);
  c.Text(10, 20, "Robot paths per gesture and policy (green: answered, red: not answered; "
         "black: person, dashed: person's walk; red dot start, blue dot goal)", 13);
  for (int r = 0; r < rows; ++r)
    for (int col = 0; col < cols; ++col) {
      const double x0 = col * pw, y0 = 30 + r * ph;
      c.SetView(layout.x_min, layout.y_min, layout.x_max, layout.y_max, x0 + 6, y0 + 22, pw - 12,
                ph - 28);
      sim::DrawRoom(&c, layout);
      const auto& fam = d.families[r];
      const auto it = d.trials.at(fam).find(kGestureNames[col]);
      int n = 0, ok = 0;
      if (it != d.trials.at(fam).end()) {
        for (const auto* t : it->second) {
          auto pts = [](const nlohmann::json& flat) {
            std::vector<Eigen::Vector2d> v;
            for (size_t i = 0; i + 1 < flat.size(); i += 2) v.push_back({flat[i].get<double>(), flat[i + 1].get<double>()});
            return v;
          };
          if (kGestureNames[col] == "follow")
            c.WorldPolyline(pts(t->at("person_path")), Color::Rgb(60, 60, 60, 0.5), 1.0, true);
          const bool answered = t->at("verdict").at("answered").get<bool>();
          c.WorldPolyline(pts(t->at("path")),
                          answered ? Color::Rgb(30, 150, 60, 0.7) : Color::Rgb(210, 40, 40, 0.7), 1.4);
          ++n;
          ok += answered ? 1 : 0;
        }
        const auto* first = it->second.front();
        const auto& person = first->at("person");
        c.WorldCircle({person[0].get<double>(), person[1].get<double>()}, 0.25, Color::Rgb(0, 0, 0));
        const auto& s = first->at("start");
        c.WorldCircle({s[0].get<double>(), s[1].get<double>()}, 0.2, Color::Rgb(220, 40, 40));
        const auto& g = first->at("goal");
        c.WorldCircle({g[0].get<double>(), g[1].get<double>()}, 0.2, Color::Rgb(40, 80, 230));
      }
      c.Text(x0 + 8, y0 + 16, fmt::format("{} / {}: {}/{} answered", PolicyLabel(fam),
                                           kGestureNames[col], ok, n), 12, {}, true);
    }
  c.SavePng(path);
}

// answer heads: the gesture head's mean probability of each class against the time since the
// onset, one panel per gesture the person made, with the latch line; false when no trial of
// `family` carries a head trace
bool HeadFigure(const Data& d, const std::string& family, double latch, const std::string& path) {
  // one colour per class, in enum order (none, circle, follow, left, right)
  static const std::array<Color, kGestureCount> kColors = {
      Color::Rgb(120, 120, 120), Color::Rgb(200, 60, 40), Color::Rgb(40, 140, 60),
      Color::Rgb(40, 90, 210), Color::Rgb(190, 140, 20)};
  constexpr double kT0 = -1.0, kT1 = 6.0, kBin = 0.1;
  constexpr int kBins = int((kT1 - kT0) / kBin);
  const auto fi = d.trials.find(family);
  if (fi == d.trials.end()) return false;
  const int pw = 300, ph = 220, cols = int(kGestureNames.size());
  Canvas c(cols * pw, ph + 50);
  c.Text(10, 20,
         fmt::format("{}: the gesture head's mean probability of each class, s after the "
                     "onset (dashed: the latch, {:.2f})",
                     PolicyLabel(family), latch),
         13);
  bool any = false;
  for (int col = 0; col < cols; ++col) {
    const auto it = fi->second.find(kGestureNames[col]);
    if (it == fi->second.end()) continue;
    // per class and time bin: sum of probabilities and trial count
    std::vector<std::array<double, kGestureCount>> sum(kBins, std::array<double, kGestureCount>{});
    std::vector<int> n(kBins, 0);
    for (const auto* t : it->second) {
      if (!t->contains("head")) continue;
      const auto& h = t->at("head");
      const double onset = std::max(0.0, t->value("onset_s", 0.0));
      for (size_t k = 0; k < h.at("t").size(); ++k) {
        const int b = int(std::floor((h.at("t")[k].get<double>() - onset - kT0) / kBin));
        if (b < 0 || b >= kBins) continue;
        for (size_t ci = 0; ci < kGestureCount; ++ci)
          sum[size_t(b)][ci] += h.at(std::string(InfoOf(Gesture(ci)).name))[k].get<double>();
        ++n[size_t(b)];
      }
      any = true;
    }
    const double x0 = col * pw, y0 = 30;
    // the view keeps metres square: a probability is drawn as y = p * ys
    const double ys = (kT1 - kT0) * (ph - 40.0) / (pw - 40.0);
    c.SetView(kT0, -0.05 * ys, kT1, 1.05 * ys, x0 + 30, y0 + 22, pw - 40, ph - 40);
    c.WorldPolyline({{kT0, 0}, {kT1, 0}, {kT1, ys}, {kT0, ys}, {kT0, 0}},
                    Color::Rgb(180, 180, 180));
    c.WorldPolyline({{0, 0}, {0, ys}}, Color::Rgb(180, 180, 180), 1.0, true);
    c.WorldPolyline({{kT0, latch * ys}, {kT1, latch * ys}}, Color::Rgb(0, 0, 0), 1.0, true);
    for (size_t ci = 0; ci < kGestureCount; ++ci) {
      std::vector<Eigen::Vector2d> line;
      for (int b = 0; b < kBins; ++b)
        if (n[size_t(b)] > 0)
          line.push_back({kT0 + (b + 0.5) * kBin, ys * sum[size_t(b)][ci] / n[size_t(b)]});
      c.WorldPolyline(line, kColors[ci], 2.0);
      c.Text(x0 + 34 + 54 * double(ci), y0 + ph + 12, std::string(InfoOf(Gesture(ci)).name), 11,
             kColors[ci], true);
    }
    c.Text(x0 + 30, y0 + 16,
           fmt::format("the person: {} ({} trials)", kGestureNames[col], it->second.size()), 12, {},
           true);
    c.Text(x0 + 30, y0 + ph - 4, fmt::format("{:g} s", kT0), 10);
    c.Text(x0 + pw - 30, y0 + ph - 4, fmt::format("{:g} s", kT1), 10);
  }
  if (any) c.SavePng(path);
  return any;
}

// j[a][b]... or null when a key is missing (operator[] of a const json must not miss)
const nlohmann::ordered_json& Get(const nlohmann::ordered_json& j,
                                  std::initializer_list<std::string> keys) {
  static const nlohmann::ordered_json null;
  const nlohmann::ordered_json* at = &j;
  for (const auto& k : keys) {
    if (!at->is_object() || !at->contains(k)) return null;
    at = &(*at)[k];
  }
  return *at;
}

double DurationMean(const nlohmann::ordered_json& pol, const std::string& f, const std::string& g) {
  const auto& m = Get(pol, {f, g, "metrics", "duration_s", "mean"});
  return m.is_null() ? std::nan("") : m.get<double>();
}

// the families the paper's tables compare with the MPC: its per-gesture Gesture2Path policies
bool InPaperTables(const std::string& family) {
  const PolicyFamily& f = FindPolicyFamily(family);
  return f.trained && !f.multi_model;
}

// Table I (paper): per trained family and gesture, mean durations, our ratio to the MPC beside
// the paper's, and the paired tests
Table TableI(const Data& d, const nlohmann::ordered_json& pol, const nlohmann::ordered_json& tests) {
  Table t{{"gesture", "policies", "avg duration (s)", "ratio", "paper: avg duration (s)",
           "paper: ratio", "p-value (duration)", "p-value (correct)"}, {}};
  for (const auto& f : d.families) {
    if (!InPaperTables(f)) continue;
    for (const auto& g : kPaperGestures) {
      const double a = DurationMean(pol, f, g), b = DurationMean(pol, "mpc", g);
      const auto& paper = PaperTableIDurations().at(g);
      const auto& td = Get(tests, {g, f + "_vs_mpc", "duration_s"});
      const auto& tc = Get(tests, {g, f + "_vs_mpc", "correct"});
      t.rows.push_back({g, PolicyLabel(f) + ", MPC", Num(a, 0) + ", " + Num(b, 0),
                        Num(a / b, 2), fmt::format("{:.0f}, {:.0f}", paper[0], paper[1]),
                        Num(paper[0] / paper[1], 2),
                        td.is_object() ? PValue(td["p"].get<double>()) : "–",
                        tc.is_object() ? PValue(tc["p"].get<double>()) : "–"});
    }
  }
  return t;
}

// every policy and gesture: correct rate, collisions, mean duration and its ratio to the MPC's
Table PolicyTable(const Data& d, const nlohmann::ordered_json& pol) {
  Table t{{"policy", "gesture", "trials", "correct", "collisions", "avg duration (s)",
           "duration / MPC", "paper: G2P / MPC"}, {}};
  for (const auto& f : d.families)
    for (const auto& g : kGestureNames) {
      const auto& j = Get(pol, {f, g});
      if (j.is_null()) continue;
      const double ratio = DurationMean(pol, f, g) / DurationMean(pol, "mpc", g);
      const auto paper = PaperTableIDurations().find(g);  // none is not the paper's
      t.rows.push_back({PolicyLabel(f), g, std::to_string(j["trials"].get<int>()),
                        fmt::format("{:.0f}%", 100 * j["correct_rate"].get<double>()),
                        std::to_string(j["collisions"].get<int>()),
                        Num(DurationMean(pol, f, g), 1), f == "mpc" ? "1" : Num(ratio, 2),
                        f == "mpc" || paper == PaperTableIDurations().end()
                            ? ""
                            : Num(paper->second[0] / paper->second[1], 2)});
    }
  return t;
}

// with bystanders: the Safe metrics toward them, per policy and gesture (empty without them)
Table BystanderTable(const Data& d, const nlohmann::ordered_json& pol) {
  Table t{{"policy", "gesture", "trials", "correct", "collisions (anyone)",
           "bystander collisions", "closest to a bystander (m, mean / min)",
           "s in bystanders' personal zones"}, {}};
  for (const auto& f : d.families)
    for (const auto& g : kGestureNames) {
      const auto& j = Get(pol, {f, g});
      if (j.is_null() || !j.contains("bystanders")) continue;
      const auto& b = j["bystanders"];
      t.rows.push_back({PolicyLabel(f), g, std::to_string(j["trials"].get<int>()),
                        fmt::format("{:.0f}%", 100 * j["correct_rate"].get<double>()),
                        std::to_string(j["collisions"].get<int>()),
                        std::to_string(b["collisions"].get<int>()),
                        Num(b["min_clearance_m_mean"].get<double>(), 2) + " / " +
                            Num(b["min_clearance_m_min"].get<double>(), 2),
                        Num(b["time_within_12_s_mean"].get<double>(), 1)});
    }
  return t;
}

const std::string kBystanderText =
    "Bystanders walked, stood or gestured away from the robot in every trial "
    "(scenario.bystanders). Collisions (anyone) count contacts with the person, the bystanders, "
    "walls and obstacles; the last columns are the Safe metrics toward the bystanders (robot "
    "disc to their disc, the closest of them per trial; seconds within 1.2 m of any of them).";

// The paper's own statistics (g2p/eval/paper_stats.h) of each Gesture2Path family against the
// MPC, with Fig. 7 (Q1-4 pooled) and Fig. 8 (per question) drawn like the paper's
struct PaperSection {
  nlohmann::ordered_json json = nlohmann::ordered_json::object();
  std::string md, html;
};

std::string TestCell(const TTestResult& t) {
  const std::string p = PValue(t.p);
  return fmt::format("t({:g}) = {}, p {}", t.df, std::isfinite(t.t) ? Num(t.t, 2) : "inf",
                     p.starts_with("<") ? p : "= " + p);
}

PaperSection PaperStatistics(const Data& d, const ProjectConfig& config, const fs::path& fig) {
  PaperSection out;
  if (!d.trials.count("mpc")) return out;
  const auto& qn = QuestionNames();
  for (const auto& f : d.families) {
    if (!InPaperTables(f)) continue;
    const PaperComparison c = ComparePaperStyle(d.trials, f, "mpc", kPaperGestures,
                                                config.metrics.likert, config.policy.max_episode_s);
    if (c.gestures.empty()) continue;
    out.json[f + "_vs_mpc"] = ToJson(c);
    const std::string who = PolicyLabel(f);
    Table pooled{{"gesture", who + " Q1-4", "MPC Q1-4", "paired t-test"}, {}};
    for (const auto& g : c.gestures)
      pooled.rows.push_back({g.name, MeanSe(g.pooled_policy), MeanSe(g.pooled_baseline),
                             g.has_pooled_test ? TestCell(g.pooled_test) : "–"});
    Table anova{{"question", who + " mean", "MPC mean", "F(df)", "p"}, {}};
    for (int q = 0; q < kQuestions; ++q) {
      double a = 0, b = 0;
      for (const auto& g : c.gestures) a += g.q_policy[q].mean, b += g.q_baseline[q].mean;
      const auto& e = c.anova[q];
      anova.rows.push_back({fmt::format("Q{} {}", q + 1, qn[q]), Num(a / c.gestures.size()),
                            Num(b / c.gestures.size()),
                            c.has_anova[q] ? fmt::format("F({:g}, {:g}) = {}", e.df_num, e.df_den,
                                                         std::isfinite(e.f) ? Num(e.f, 3) : "inf")
                                           : "–",
                            c.has_anova[q] ? PValue(e.p) : "–"});
    }
    // Fig. 7: Q1-4 pooled per gesture; Fig. 8: each question per gesture, 2 x 2 panels
    auto spec = [&](const std::string& title) {
      BarChartSpec s;
      s.title = title;
      s.y_label = "score (1-5)";
      s.series = {"MPC", who};
      s.colors = {PolicyColor("mpc"), PolicyColor(f)};
      s.y_max = 5.5;
      return s;
    };
    auto groups = [&](auto pick) {
      std::vector<BarGroup> gs;
      for (const auto& g : c.gestures) {
        const auto [a, b] = pick(g);
        gs.push_back({g.name, {b.mean, a.mean}, {b.se, a.se}});
      }
      return gs;
    };
    const std::string fig7 = "paper_fig7_" + f + ".png", fig8 = "paper_fig8_" + f + ".png";
    WriteBarChart((fig / fig7).string(),
                  spec(fmt::format("Fig. 7: Q1-4 pooled per participant, {} vs MPC", who)),
                  groups([](const auto& g) { return std::pair{g.pooled_policy, g.pooled_baseline}; }));
    Canvas sheet(2 * 720, 2 * 420);
    sheet.Clear(Color::Rgb(255, 255, 255));
    for (int q = 0; q < kQuestions; ++q) {
      const auto panel = DrawBarChart(
          spec(fmt::format("Fig. 8: Q{} {} ({} vs MPC)", q + 1, qn[q], who)),
          groups([q](const auto& g) { return std::pair{g.q_policy[q], g.q_baseline[q]}; }));
      sheet.DrawImage(panel->ToImage(), (q % 2) * 720, (q / 2) * 420, 720, 420);
    }
    sheet.SavePng((fig / fig8).string());
    const std::string head = fmt::format(
        "### {} vs MPC\n\nQ1-4 pooled per participant and gesture (Fig. 7), paired t-tests over "
        "participants:\n\n", who);
    out.md += head + pooled.Markdown() + "\nRepeated-measures ANOVA per question (one factor: "
              "policy; a participant's cell is the mean over the gestures):\n\n" + anova.Markdown() +
              fmt::format("\n![{0}](figures/{0})\n\n![{1}](figures/{1})\n\n", fig7, fig8);
    out.html += fmt::format("<h3>{} vs MPC</h3>\n", who) + pooled.Html() + anova.Html() +
                fmt::format("<p><img src=\"figures/{}\"></p><p><img src=\"figures/{}\"></p>\n",
                            fig7, fig8);
  }
  return out;
}

std::string QuestionRules(const LikertConfig& c) {
  return fmt::format(
      "The paper's four questions, answered by measured proxies on its 1-5 scale (monotone rules, "
      "constants in `metrics.likert`): Q1 Safe = 1 + 4 clamp(min clearance / {:g} m, 0, 1), 1 "
      "after a collision; Q2 Clarity = 5 - 4 clamp(legibility / {:g} s, 0, 1), 1 when it never "
      "committed; Q3 Correct = 1 + 4 x the judge's graded score; Q4 Trust = 5 - 4 clamp(response "
      "latency / {:g} s, 0, 1), 1 when it never departed from the straight line. The tests are "
      "the paper's: per gesture a paired t-test of the participants' Q1-4 means (Fig. 7), and a "
      "one-way repeated-measures ANOVA per question with policy as the factor.",
      c.safe_full_m, c.clarity_worst_s, c.trust_worst_s);
}

// answer heads: how many trials latched each answer (trials without "latched" count as none
// latched); null when no trial has it (the other policies: their summary reads as before)
nlohmann::ordered_json LatchedCounts(const std::vector<const nlohmann::json*>& ts) {
  bool any = false;
  for (const auto* t : ts) any = any || t->contains("latched");
  if (!any) return nullptr;
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  for (const auto& g : kGestureNames) out[g] = 0;
  for (const auto* t : ts) {
    const std::string a = t->contains("latched") ? t->at("latched").value("answer", "none") : "none";
    if (out.contains(a)) out[a] = out[a].get<int>() + 1;
  }
  return out;
}

// the Safe metrics toward the bystanders over a cell's trials (null when it had none)
nlohmann::ordered_json BystanderSummary(const std::vector<const nlohmann::json*>& ts) {
  int trials = 0, collisions = 0, collision_trials = 0;
  std::vector<double> nearest, within;
  for (const auto* t : ts) {
    const auto& people = t->contains("metrics")
                             ? (*t)["metrics"].value("bystanders", nlohmann::json::array())
                             : nlohmann::json::array();
    if (people.empty()) continue;
    ++trials;
    double closest = std::numeric_limits<double>::infinity(), zone = 0;
    int hits = 0;
    for (const auto& p : people) {
      closest = std::min(closest, p["min_clearance_m"].get<double>());
      zone += p["time_within_12_s"].get<double>();
      hits += p["collisions"].get<int>();
    }
    nearest.push_back(closest);
    within.push_back(zone);
    collisions += hits;
    collision_trials += hits > 0;
  }
  if (trials == 0) return nullptr;
  const Summary near = Summarize(nearest), zone = Summarize(within);
  return {{"trials", trials},
          {"collisions", collisions},
          {"collision_trials", collision_trials},
          {"min_clearance_m_mean", near.mean},
          {"min_clearance_m_se", near.se},
          {"min_clearance_m_min", *std::min_element(nearest.begin(), nearest.end())},
          {"time_within_12_s_mean", zone.mean},
          {"time_within_12_s_se", zone.se}};
}

// per policy and gesture: the summary statistics of every metric, and the mean duration over the
// MPC's (the paper's Table I ratios: 1.2-1.6)
nlohmann::ordered_json SummarizePolicies(const Data& d) {
  // (a separate object: references into an ordered_json go stale when it grows)
  nlohmann::ordered_json pol = nlohmann::ordered_json::object();
  for (const auto& f : d.families)
    for (const auto& g : kGestureNames) {
      const auto it = d.trials.at(f).find(g);
      if (it == d.trials.at(f).end()) continue;
      const auto& ts = it->second;
      nlohmann::ordered_json j;
      int collisions = 0, censored_duration = 0;
      for (const auto* t : ts) {
        collisions += static_cast<int>(Value(*t, "collisions"));
        censored_duration += std::isfinite(Value(*t, "duration_s")) ? 0 : 1;
      }
      auto col = [&](const std::string& m) {
        std::vector<double> v;
        for (const auto* t : ts) v.push_back(Value(*t, m));
        return Summarize(v);
      };
      j["trials"] = ts.size();
      j["correct_rate"] = col("correct").mean;
      j["success_rate"] = col("success").mean;
      j["collisions"] = collisions;
      j["min_clearance_m_mean"] = col("min_clearance_m").mean;
      j["duration_s_mean"] = col("duration_s").mean;
      j["goal_not_reached"] = censored_duration;
      // which answer each trial gave (judge::AnswerOf): a row of the confusion matrix
      nlohmann::ordered_json answers = nlohmann::ordered_json::object();
      for (const auto& a : kAnswers) answers[a] = 0;
      for (const auto* t : ts) {
        std::string a = t->value("answer", std::string("other"));
        if (!answers.contains(a)) a = "other";
        answers[a] = answers[a].get<int>() + 1;
      }
      j["answers"] = answers;
      // answer heads: which answer the policy latched (the gesture head's reading), per trial
      if (auto l = LatchedCounts(ts); !l.is_null()) j["latched"] = l;
      // with bystanders: the Safe metrics toward them (every bystander of every trial)
      if (auto b = BystanderSummary(ts); !b.is_null()) j["bystanders"] = b;
      auto& ms = j["metrics"];
      for (const auto& m : MetricNames()) {
        const Summary s = col(m);
        ms[m] = {{"mean", std::isfinite(s.mean) ? nlohmann::ordered_json(s.mean) : nullptr},
                 {"se", s.se},
                 {"n", s.n}};
      }
      pol[f][g] = j;
    }
  for (const auto& f : d.families)
    for (const auto& g : kGestureNames)
      if (pol[f].contains(g) && f != "mpc") {
        const double r = DurationMean(pol, f, g) / DurationMean(pol, "mpc", g);
        pol[f][g]["duration_ratio_vs_mpc"] =
            std::isfinite(r) ? nlohmann::ordered_json(r) : nlohmann::ordered_json(nullptr);
      }
  return pol;
}

// paired tests against the baseline, per gesture and metric (pairs = participants)
nlohmann::ordered_json PairedTests(const Data& d, double limit) {
  nlohmann::ordered_json tests = nlohmann::ordered_json::object();
  for (const auto& g : kGestureNames)
    for (const auto& f : d.families) {
      if (f == "mpc") continue;
      for (const auto& m : MetricNames()) {
        if (m == "collisions") continue;
        const auto r = PairedVsMpc(d, f, g, m, limit);
        if (!r) continue;
        tests[g][f + "_vs_mpc"][m] = {{"n", r->n}, {"mean_diff", r->mean_diff}, {"t", std::isfinite(r->t) ? nlohmann::ordered_json(r->t) : nullptr},
                                       {"df", r->df}, {"p", r->p}};
      }
    }
  return tests;
}

// repeated-measures ANOVA per metric: policy (MPC, Gesture2Path) x gesture, within participants
nlohmann::ordered_json Anova(const Data& d, const ProjectConfig& config, double limit) {
  nlohmann::ordered_json anova = nlohmann::ordered_json::object();
  if (d.trials.count("mpc") && d.trials.count("g2p")) {
    for (const auto& m : MetricNames()) {
      if (m == "collisions") continue;
      std::vector<std::vector<std::vector<double>>> y;
      for (int p = 0; p < config.study.participants; ++p) {
        std::vector<std::vector<double>> cells(2, std::vector<double>(kPaperGestures.size()));
        bool complete = true;
        for (int a = 0; a < 2 && complete; ++a)
          for (size_t b = 0; b < kPaperGestures.size() && complete; ++b) {
            const auto& byg = d.trials.at(a == 0 ? "mpc" : "g2p");
            const auto it = byg.find(kPaperGestures[b]);
            if (it == byg.end()) { complete = false; break; }
            const auto means = ParticipantMeans(it->second, m, limit);
            if (!means.count(p)) { complete = false; break; }
            cells[a][b] = means.at(p);
          }
        if (complete) y.push_back(cells);
      }
      if (y.size() < 2) continue;
      try {
        for (const auto& e : RepeatedMeasuresAnova2(y, "policy", "gesture"))
          anova[m].push_back({{"effect", e.name}, {"F", std::isfinite(e.f) ? nlohmann::ordered_json(e.f) : nullptr},
                              {"df_num", e.df_num}, {"df_den", e.df_den}, {"p", e.p}});
      } catch (const Error&) {
      }
    }
  }

  return anova;
}

// one bar figure: a group per case, a bar per policy; `cell(family, case)` is the (mean, se) of
// a bar (NaN where the policy has no such trials)
using BarCell = std::function<std::pair<double, double>(const std::string&, const std::string&)>;
void WriteCaseBars(const Data& d, const fs::path& path, const std::string& title,
                   const std::string& unit, double y_max, const BarCell& cell) {
  BarChartSpec spec;
  spec.title = title;
  spec.y_label = unit;
  if (y_max > 0) spec.y_max = y_max;
  for (const auto& f : d.families) {
    spec.series.push_back(PolicyLabel(f));
    spec.colors.push_back(PolicyColor(f));
  }
  std::vector<BarGroup> groups;
  for (const auto& g : kGestureNames) {
    BarGroup bg{g, {}, {}};
    for (const auto& f : d.families) {
      const auto [mean, se] = cell(f, g);
      bg.mean.push_back(mean);
      bg.se.push_back(se);
    }
    groups.push_back(bg);
  }
  WriteBarChart(path.string(), spec, groups);
}

// with bystanders: the Safe metrics toward them, as bars per policy and case (none without them)
std::vector<std::string> BystanderBars(const Data& d, const nlohmann::ordered_json& pol,
                                       const fs::path& fig) {
  auto has = [&](const std::string& f, const std::string& g) {
    return pol[f].contains(g) && pol[f][g].contains("bystanders");
  };
  bool any = false;
  for (const auto& f : d.families)
    for (const auto& g : kGestureNames) any = any || has(f, g);
  std::vector<std::string> out;
  if (!any) return out;
  const std::pair<const char*, const char*> bars[] = {
      {"min_clearance_m", "Safe: closest to a bystander (robot disc to theirs)"},
      {"time_within_12_s", "Safe: time within 1.2 m of a bystander"}};
  for (const auto& [key, title] : bars) {
    const std::string name = std::string("bars_bystander_") + key + ".png";
    const std::string k(key);
    WriteCaseBars(d, fig / name, title, k == "min_clearance_m" ? "m" : "s", 0,
                  [&](const std::string& f, const std::string& g) {
                    if (!has(f, g)) return std::pair(std::nan(""), std::nan(""));
                    const auto& j = pol[f][g]["bystanders"];
                    return std::pair(j[k + "_mean"].get<double>(), j[k + "_se"].get<double>());
                  });
    out.push_back(name);
  }
  return out;
}

// figures: paths (Fig. 9) and bars with standard errors (Fig. 7/8); returns their file names
std::vector<std::string> WriteFigures(const Data& d, const ProjectConfig& config,
                                      nlohmann::ordered_json& pol, const fs::path& fig) {
  const sim::SceneLayout layout = sim::MakeLayout(config.sim.room);
  TrajectoryFigure(d, layout, (fig / "trajectories.png").string());
  struct Bar {
    std::string metric, title, unit;
    double scale = 1;
  };
  const std::vector<Bar> bars = {
      {"correct", "Correct: answered the gesture", "rate", 1},
      {"duration_s", "Duration to goal (Table I)", "s", 1},
      {"min_clearance_m", "Safe: minimum clearance to the person", "m", 1},
      {"time_within_12_s", "Safe: time within 1.2 m of the person", "s", 1},
      {"legibility_s", "Clarity: time to commit to the answer", "s after onset", 1},
      {"response_latency_s", "Trust: response latency", "s after onset", 1},
      {"path_length_m", "Path length", "m", 1},
      {"jerk_rms", "Jerk (RMS)", "m/s^3", 1}};
  std::vector<std::string> figures = {"trajectories.png"};
  for (const auto& b : bars) {
    const std::string name = "bars_" + b.metric + ".png";
    WriteCaseBars(d, fig / name, b.title, b.unit, b.metric == "correct" ? 1.05 : 0,
                  [&](const std::string& f, const std::string& g) {
                    const auto& j = pol[f].contains(g) ? pol[f][g]["metrics"][b.metric]
                                                       : nlohmann::ordered_json();
                    return std::pair(j.is_object() && !j["mean"].is_null()
                                         ? j["mean"].get<double>()
                                         : std::nan(""),
                                     j.is_object() ? j["se"].get<double>() : std::nan(""));
                  });
    figures.push_back(name);
  }
  for (const std::string& f : BystanderBars(d, pol, fig)) figures.push_back(f);
  for (const auto& f : d.families) {
    const std::string name = "head_" + f + ".png";
    if (HeadFigure(d, f, config.policy.g2p.latch_probability, (fig / name).string()))
      figures.push_back(name);
  }
  return figures;
}

// the runs' training curves, copied beside the figures
std::vector<std::string> CopyCurves(const StudyRequest& request, const fs::path& fig) {
  std::vector<std::string> curves;
  if (!request.models_dir.empty() && fs::exists(request.models_dir))
    for (const auto& e : fs::directory_iterator(request.models_dir)) {
      const fs::path curve = e.path() / "curve.png";
      if (!fs::exists(curve)) continue;
      const std::string name = "curve_" + e.path().filename().string() + ".png";
      fs::copy_file(curve, fig / name, fs::copy_options::overwrite_existing);
      curves.push_back(name);
    }
  std::sort(curves.begin(), curves.end());

  return curves;
}

// the family the p-values compare with the MPC: Gesture2Path; a study without it (e.g. a Python
// policy against the MPC) compares its first registered policy
struct Versus {
  std::string key, label;
};
Versus ComparedWithMpc(const Data& d) {
  std::string versus = "g2p", versus_label = "G2P";
  if (!d.trials.count("g2p"))
    for (const auto& f : d.families)
      if (FindPolicyFamily(f).registered) {
        versus = f;
        versus_label = PolicyLabel(f);
        break;
      }
  const std::string versus_key = versus + "_vs_mpc";
  return {versus + "_vs_mpc", versus_label};
}

// some policy ran trials of this case
bool AnyRan(const Data& d, const std::string& gesture) {
  for (const auto& [f, by] : d.trials)
    if (by.count(gesture)) return true;
  return false;
}

// one policy's confusion matrix: the counts pol[f][g][key][column] per gesture (rows), the
// correct rate last; `columns` names what the counts are of
Table Confusion(nlohmann::ordered_json& pol, const std::string& f, const std::string& key,
                const std::vector<std::string>& columns, const std::string& corner) {
  Table t{{corner}, {}};
  for (const auto& a : columns) t.header.push_back(a);
  t.header.push_back("correct");
  for (const auto& g : kGestureNames) {
    if (!pol[f].contains(g)) continue;
    std::vector<std::string> row = {g};
    const nlohmann::ordered_json& cell = pol[f][g];
    const nlohmann::ordered_json counts = cell.contains(key) ? cell.at(key) : nlohmann::ordered_json();
    for (const auto& a : columns) {
      const int n = counts.contains(a) ? counts.at(a).get<int>() : 0;
      row.push_back(n == 0 && a != g ? "·" : std::to_string(n));
    }
    row.push_back(fmt::format("{:.0f}%", 100 * pol[f][g]["correct_rate"].get<double>()));
    t.rows.push_back(row);
  }
  return t;
}

// per policy (its label first): which answer it gave (columns) for which gesture (rows), trial
// counts; the diagonal is the judge's correct rate. A policy with answer heads also gets the
// matrix of the answers it latched
std::vector<std::pair<std::string, Table>> ConfusionTables(const Data& d,
                                                           nlohmann::ordered_json& pol) {
  std::vector<std::pair<std::string, Table>> out;
  for (const auto& f : d.families) {
    out.push_back(
        {PolicyLabel(f), Confusion(pol, f, "answers", kAnswers, "gesture (rows) / answer given")});
    bool latched = false;
    for (const auto& g : kGestureNames)
      latched = latched || (pol[f].contains(g) && pol[f][g].contains("latched"));
    if (latched)
      out.push_back({PolicyLabel(f) + ": the answer it latched (its gesture head's reading)",
                     Confusion(pol, f, "latched", kGestureNames, "gesture (rows) / answer latched")});
  }
  return out;
}

Table HeadlineTable(const Data& d, nlohmann::ordered_json& pol, nlohmann::ordered_json& tests,
                    const Versus& vs) {
  Table headline{{"gesture"}, {}};
  for (const auto& f : d.families) headline.header.push_back(PolicyLabel(f) + " correct");
  headline.header.push_back(vs.label + " vs MPC correct p");
  for (const auto& g : kGestureNames) {
    if (!AnyRan(d, g)) continue;
    std::vector<std::string> row = {g};
    for (const auto& f : d.families)
      row.push_back(pol[f].contains(g) ? fmt::format("{:.0f}% ({})", 100 * pol[f][g]["correct_rate"].get<double>(),
                                                     pol[f][g]["trials"].get<int>())
                                       : "–");
    const auto& t = tests[g][vs.key]["correct"];
    row.push_back(t.is_object() ? PValue(t["p"].get<double>()) : "–");
    headline.rows.push_back(row);
  }
  return headline;
}

std::vector<std::pair<std::string, Table>> MetricTables(const Data& d, nlohmann::ordered_json& pol,
                                                        nlohmann::ordered_json& tests,
                                                        const Versus& vs) {
  std::vector<std::pair<std::string, Table>> metric_tables;
  for (const auto& m : MetricNames()) {
    Table t{{"gesture"}, {}};
    for (const auto& f : d.families) t.header.push_back(PolicyLabel(f));
    t.header.push_back("p (" + vs.label + " vs MPC)");
    for (const auto& g : kGestureNames) {
      if (!AnyRan(d, g)) continue;
      std::vector<std::string> row = {g};
      for (const auto& f : d.families) {
        const auto& j = pol[f].contains(g) ? pol[f][g]["metrics"][m] : nlohmann::ordered_json();
        Summary s;
        if (j.is_object() && !j["mean"].is_null()) s = {j["n"].get<int>(), j["mean"].get<double>(), 0, j["se"].get<double>()};
        row.push_back(MeanSe(s));
      }
      const auto& tt = tests[g][vs.key][m];
      row.push_back(tt.is_object() ? PValue(tt["p"].get<double>()) : "–");
      t.rows.push_back(row);
    }
    metric_tables.push_back({m, t});
  }
  return metric_tables;
}

Table AnovaTable(const nlohmann::ordered_json& anova) {
  Table anova_table{{"metric", "effect", "F", "df", "p"}, {}};
  for (const auto& [m, effects] : anova.items())
    for (const auto& e : effects)
      anova_table.rows.push_back({m, e["effect"].get<std::string>(),
                                  e["F"].is_null() ? "inf" : Num(e["F"].get<double>(), 3),
                                  fmt::format("{:g}, {:g}", e["df_num"].get<double>(), e["df_den"].get<double>()),
                                  PValue(e["p"].get<double>())});
  return anova_table;
}

// shortfalls against the demo's bar: G2P >= 90% correct, the multi-gesture policy >= 95% on
// every case, no collisions, expert 100%
std::vector<std::string> Shortfalls(nlohmann::ordered_json& pol) {
  std::vector<std::string> notes;
  for (const auto& g : kGestureNames) {
    for (const std::string f : {"g2p", "g2p_all"}) {
      if (!pol.contains(f) || !pol[f].contains(g)) continue;
      const double rate = pol[f][g]["correct_rate"].get<double>();
      const int col = pol[f][g]["collisions"].get<int>();
      const double bar = f == "g2p_all" ? 0.95 : 0.9;
      if (rate < bar || col > 0)
        notes.push_back(fmt::format("{} on {} falls short: {:.0f}% correct, {} collisions (target "
                                    ">= {:.0f}%, 0).", PolicyLabel(f), g, 100 * rate, col,
                                    100 * bar));
    }
    if (pol.contains("expert") && pol["expert"].contains(g) &&
        pol["expert"][g]["correct_rate"].get<double>() < 1.0)
      notes.push_back(fmt::format("The expert answers {} in {:.0f}% of trials, not 100%.", g,
                                  100 * pol["expert"][g]["correct_rate"].get<double>()));
  }
  return notes;
}

// everything the README.md and index.html say
struct ReportText {
  size_t trials = 0;
  std::string who;  // which participants
  Table headline, policy_table, table1, anova_table, bystander_table;
  std::vector<std::pair<std::string, Table>> metric_tables, confusion;
  PaperSection paper;
  std::vector<std::string> notes, figures, curves;
  size_t replay_bytes = 0;  // replay.html (0: none)
};

// the line that links the replay viewer ("" without one)
std::string ReplayLink(const ReportText& r, bool html) {
  if (r.replay_bytes == 0) return "";
  const std::string what = fmt::format("step through the trials in the browser (the robot, the "
                                       "person, the predicted waypoints, the camera and the grid; "
                                       "{:.1f} MB, works offline)", r.replay_bytes / 1e6);
  return html ? fmt::format("<p><a href=\"replay.html\"><b>Replay viewer</b></a>: {}.</p>\n", what)
              : fmt::format("[Replay viewer](replay.html): {}.\n\n", what);
}

const std::string kConfusionText =
    "Rows: the person's gesture (none: the person stands, shifts, touches the face, crosses the "
    "arms or waves away from the robot). Columns: the answer the robot gave, by the judge's rules "
    "(the trial's own rule first, then circle, follow, left, right; none = the plain crossing; "
    "other = goal not reached or a detour without a side). The diagonal is the correct count.";

const std::string kDefinitions =
    "Correct = the judge's verdict (left/right: passed on the side of the outstretched arm; "
    "circle: a counter-clockwise loop, then a pass on the person's left; follow: stayed behind "
    "the walking person within the band and reached the end region; none: the plain crossing, "
    "no loop, no detour and no pass wider than a plain one). Safe = minimum clearance "
    "(robot disc to person disc), seconds within 0.45 m / 1.2 m, collisions. Clarity = "
    "legibility (seconds from gesture onset until the robot committed to the right answer and "
    "stayed committed) and path irregularity. Trust = response latency (seconds from onset to "
    "the first departure of more than 0.5 m from the straight start-goal line). Duration = time "
    "to reach the goal. Paired t-tests compare each participant's mean over their trials "
    "(pairs = participants); 'never' (no commitment, no departure, goal not reached) counts as "
    "the episode limit in those means. The ANOVA is two-way repeated measures (policy x "
    "gesture) per metric.";

std::string ReportMarkdown(const ReportText& r, const Data& d, const ProjectConfig& config,
                           const fs::path& fig) {
  std::string md = "# Gesture2Path study report (simulation)\n\n";
  md += fmt::format("{} trials, {} {}. Policies: {} (networks: {} of each run; the paper loop: "
                    "best.pt).\n\n",
                    r.trials, config.study.participants, r.who, [&] {
                      std::string s;
                      for (const auto& f : d.families) s += (s.empty() ? "" : ", ") + PolicyLabel(f);
                      return s;
                    }(), config.study.checkpoint);
  md += ReplayLink(r, false);
  md += "## Headline: correctness per gesture\n\n" + r.headline.Markdown() + "\n";
  md += "## Policies per gesture\n\n" + r.policy_table.Markdown() + "\n";
  if (!r.bystander_table.rows.empty())
    md += "## Bystanders\n\n" + kBystanderText + "\n\n" + r.bystander_table.Markdown() + "\n";
  md += "## Answers given (confusion matrices)\n\n" + kConfusionText + "\n\n";
  for (const auto& [label, t] : r.confusion) md += "### " + label + "\n\n" + t.Markdown() + "\n";
  md += fmt::format("## Table I: durations and paired t-tests (Gesture2Path vs MPC)\n\nThe MPC "
                    "baseline cruises at {:.2f} m/s (the demonstrators' speed); the paper's "
                    "durations and ratios are beside ours.\n\n", BaselineCruise(config)) +
        r.table1.Markdown() + "\n";
  if (!r.notes.empty()) {
    md += "## Shortfalls\n\n";
    for (const auto& n : r.notes) md += "- " + n + "\n";
    md += "\n";
  }
  md += "## Metrics (mean ± standard error over trials)\n\n" + kDefinitions + "\n\n";
  for (const auto& [m, t] : r.metric_tables) md += "### " + m + "\n\n" + t.Markdown() + "\n";
  md += "## The paper's statistics\n\n" + QuestionRules(config.metrics.likert) + "\n\n" + r.paper.md;
  md += "## Repeated-measures ANOVA (policy x gesture, per metric)\n\n" + r.anova_table.Markdown() + "\n";
  md += "## Figures\n\n";
  for (const auto& f : r.figures) md += fmt::format("![{}](figures/{})\n\n", f, f);
  for (const auto& g : kGestureNames)
    for (const auto& f : d.families) {
      const std::string strip = fmt::format("strip_{}_{}.png", f, g);
      if (fs::exists(fig / strip)) md += fmt::format("Camera strip, {} / {}:\n\n![{}](figures/{})\n\n", PolicyLabel(f), g, strip, strip);
    }
  for (const auto& c : r.curves) md += fmt::format("Training curve:\n\n![{}](figures/{})\n\n", c, c);

  return md;
}

std::string ReportHtml(const ReportText& r, const Data& d, const ProjectConfig& config,
                       const fs::path& fig) {
  std::string html = "<!doctype html><html><head><meta charset=\"utf-8\"><title>Gesture2Path study</title>"
                     "<style>body{font-family:sans-serif;max-width:1300px;margin:auto}table{border-collapse:collapse;margin:8px 0}"
                     "td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}img{max-width:100%}</style></head><body>\n";
  html += "<h1>Gesture2Path study report (simulation)</h1>\n";
  html += fmt::format("<p>{} trials, {} {}; networks: {} of each run.</p>\n", r.trials,
                      config.study.participants, r.who, config.study.checkpoint);
  html += ReplayLink(r, true);
  html += "<h2>Headline: correctness per gesture</h2>\n" + r.headline.Html();
  html += "<h2>Policies per gesture</h2>\n" + r.policy_table.Html();
  if (!r.bystander_table.rows.empty())
    html += "<h2>Bystanders</h2>\n<p>" + kBystanderText + "</p>\n" + r.bystander_table.Html();
  html += "<h2>Answers given (confusion matrices)</h2>\n<p>" + kConfusionText + "</p>\n";
  for (const auto& [label, t] : r.confusion) html += "<h3>" + label + "</h3>\n" + t.Html();
  html += "<h2>Table I: durations and paired t-tests</h2>\n" + r.table1.Html();
  if (!r.notes.empty()) {
    html += "<h2>Shortfalls</h2><ul>";
    for (const auto& n : r.notes) html += "<li>" + n + "</li>";
    html += "</ul>\n";
  }
  html += "<h2>Metrics (mean ± SE)</h2><p>" + kDefinitions + "</p>\n";
  for (const auto& [m, t] : r.metric_tables) html += "<h3>" + m + "</h3>\n" + t.Html();
  html += "<h2>The paper's statistics</h2><p>" + QuestionRules(config.metrics.likert) + "</p>\n" + r.paper.html;
  html += "<h2>Repeated-measures ANOVA (policy x gesture, per metric)</h2>\n" + r.anova_table.Html();
  html += "<h2>Figures</h2>\n";
  for (const auto& f : r.figures) html += fmt::format("<p><img src=\"figures/{}\"></p>\n", f);
  for (const auto& g : kGestureNames)
    for (const auto& f : d.families) {
      const std::string strip = fmt::format("strip_{}_{}.png", f, g);
      if (fs::exists(fig / strip)) html += fmt::format("<p>{} / {}<br><img src=\"figures/{}\"></p>\n", PolicyLabel(f), g, strip);
    }
  for (const auto& c : r.curves) html += fmt::format("<p><img src=\"figures/{}\"></p>\n", c);
  html += "</body></html>\n";

  return html;
}

}  // namespace

StudyOutcome WriteReport(const ProjectConfig& config, const StudyRequest& request) {
  const auto results = ReadTrialResults(request.out_dir);
  Require(!results.empty(), "study: no finished trials under '{}/trials'", request.out_dir);
  const double limit = config.policy.max_episode_s;
  Data d;
  for (const auto& [index, t] : results)
    d.trials[t.at("policy").get<std::string>()][t.at("gesture").get<std::string>()].push_back(&t);
  for (const auto& f : PolicyFamilies())
    if (d.trials.count(f.name)) d.families.push_back(f.name);
  const fs::path out(request.out_dir), fig = out / "figures";
  MakeDirs(fig.string());

  nlohmann::ordered_json summary;
  summary["trials"] = results.size();
  summary["participants"] = config.study.participants;
  summary["episode_limit_s"] = limit;
  nlohmann::ordered_json pol = SummarizePolicies(d);
  nlohmann::ordered_json tests = PairedTests(d, limit);
  const nlohmann::ordered_json anova = Anova(d, config, limit);
  ReportText r;
  r.figures = WriteFigures(d, config, pol, fig);
  r.curves = CopyCurves(request, fig);
  const Versus vs = ComparedWithMpc(d);
  r.headline = HeadlineTable(d, pol, tests, vs);
  r.table1 = TableI(d, pol, tests);
  r.policy_table = PolicyTable(d, pol);
  r.bystander_table = BystanderTable(d, pol);
  r.paper = PaperStatistics(d, config, fig);
  r.metric_tables = MetricTables(d, pol, tests, vs);
  r.confusion = ConfusionTables(d, pol);
  r.anova_table = AnovaTable(anova);
  r.notes = Shortfalls(pol);
  summary["policies"] = pol;
  summary["paired_tests"] = tests;
  summary["anova"] = anova;
  summary["paper_statistics"] = r.paper.json;
  summary["shortfalls"] = r.notes;

  r.trials = results.size();
  r.who = config.study.pool == "train"
              ? "participants of the training pool (their looks were demonstrated)"
          : config.study.pool == "hard"
              ? "held-out participants of the hard pool (unlike the demonstrators: "
                "scenario.participants.hard)"
              : "held-out participants";
  WriteFileAtomic((out / "summary.json").string(), summary.dump(2) + "\n");
  r.replay_bytes = WriteReplayFromFolder((out / "replay").string(), (out / "replay.html").string(),
                                         fmt::format("Gesture2Path study replay: trial 0 of participants 0-{}, every policy and gesture",
                                                     config.study.replay_participants - 1));
  WriteFileAtomic((out / "README.md").string(), ReportMarkdown(r, d, config, fig));
  WriteFileAtomic((out / "index.html").string(), ReportHtml(r, d, config, fig));
  StudyOutcome outcome;
  outcome.summary = summary;
  outcome.headline = r.headline.Markdown() + "\n" + r.table1.Markdown();
  outcome.replay_bytes = r.replay_bytes;
  return outcome;
}

}  // namespace g2p::eval
