// The study runner end to end on a tiny plan: which checkpoint of a run folder it loads, and what
// its report says about it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <set>
#include <string>

#include "g2p/core/config.h"
#include "g2p/core/fileio.h"
#include "g2p/core/gesture.h"
#include "g2p/eval/project_config.h"
#include "g2p/eval/study.h"
#include "g2p/model/predictor.h"
#include "g2p/sim/person.h"
#include "g2p_test_support.h"

namespace g2p::eval {
namespace {

namespace fs = std::filesystem;
using test_support::ErrorOf;

TEST(Study, LoadsTheConfiguredCheckpointOfEachRun) {
  const fs::path dir = fs::temp_directory_path() / ("g2p_study_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  // configs/demo.yaml cut to two short left trials of the left/right policy
  ProjectConfig c =
      LoadConfig<ProjectConfig>(std::string(G2P_SOURCE_DIR) + "/configs/demo.yaml");
  c.study.participants = 2;
  c.study.g2p_trials = Trials(0, 0, 1, 0);
  c.study.mpc_trials = Trials(0, 0, 0, 0);
  c.study.expert_trials = Trials(0, 0, 0, 0);
  c.study.multi = false;
  c.study.workers = 1;
  c.policy.max_episode_s = 3;
  c.study.checkpoint = "best.pt";  // the paper's rule (the demo config loads last.pt)
  // a run folder with last.pt only (an untrained net of the camera's and grid's size)
  model::NetConfig net = c.train.net;
  net.image_size = c.sim.camera.resolution;
  net.grid_size = c.sim.occupancy.size;
  fs::create_directories(dir / "runs" / "left_right");
  model::WriteRandomCheckpoint((dir / "runs" / "left_right" / "last.pt").string(), net, 1);

  StudyRequest r;
  r.models_dir = (dir / "runs").string();
  r.out_dir = (dir / "report").string();
  r.policies = {"g2p"};
  r.progress = false;
  const std::string e = ErrorOf([&] { RunStudy(c, r); });
  EXPECT_NE(e.find("left_right/best.pt"), std::string::npos) << e;

  c.study.checkpoint = "last.pt";
  const StudyOutcome out = RunStudy(c, r);
  EXPECT_EQ(out.trials, 2);
  EXPECT_EQ(out.run_now, 2);
  EXPECT_NE(ReadFile((dir / "report" / "README.md").string()).find("networks: last.pt of each run"),
            std::string::npos);

  // closed-loop validation on the demonstrators' pool says so in the report
  c.study.pool = "train";
  r.out_dir = (dir / "report_train").string();
  EXPECT_EQ(RunStudy(c, r).run_now, 2);
  const std::string readme = ReadFile((dir / "report_train" / "README.md").string());
  EXPECT_NE(readme.find("2 participants of the training pool"), std::string::npos) << readme;
  EXPECT_EQ(readme.find("held-out"), std::string::npos);
  c.study.pool = "test";
  EXPECT_NE(ErrorOf([&] { c.study.Validate(); }).find("pool must be eval, hard or train"),
            std::string::npos);
  c.study.pool = "eval";

  // the paper loop loads best.pt whatever study.checkpoint says, on the same paired trials
  r.out_dir = (dir / "report_paper").string();
  r.policies = {"g2p", "g2p_paper", "mpc"};
  c.study.mpc_trials = Trials(0, 0, 1, 0);
  EXPECT_NE(ErrorOf([&] { RunStudy(c, r); }).find("left_right/best.pt"), std::string::npos);
  fs::copy_file(dir / "runs" / "left_right" / "last.pt", dir / "runs" / "left_right" / "best.pt");
  const StudyOutcome paper = RunStudy(c, r);
  EXPECT_EQ(paper.trials, 6);
  const auto& pol = paper.summary["policies"];
  ASSERT_TRUE(pol.contains("g2p_paper")) << pol.dump();
  EXPECT_EQ(pol["g2p_paper"]["left"]["trials"].get<int>(), 2);
  EXPECT_TRUE(pol["g2p_paper"]["left"].contains("correct_rate"));
  EXPECT_TRUE(pol["g2p_paper"]["left"].contains("duration_ratio_vs_mpc"));
  EXPECT_TRUE(paper.summary["paper_statistics"].contains("g2p_paper_vs_mpc"));
  std::set<uint64_t> seeds_g2p, seeds_paper;
  for (const auto& [i, t] : ReadTrialResults(r.out_dir))
    (t["policy"] == "g2p" ? seeds_g2p : t["policy"] == "g2p_paper" ? seeds_paper : seeds_g2p)
        .insert(t["seed"].get<uint64_t>());
  EXPECT_EQ(seeds_g2p, seeds_paper) << "paired: the same scenario seeds";
  const std::string paper_readme = ReadFile((dir / "report_paper" / "README.md").string());
  EXPECT_NE(paper_readme.find("G2P (paper loop)"), std::string::npos);
  EXPECT_NE(paper_readme.find("The paper's statistics"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "report_paper" / "figures" / "paper_fig7_g2p.png"));
  EXPECT_NE(ErrorOf([&] { MakeTrials(c.study, {"g2p", "rl"}); }).find("unknown policy 'rl'"),
            std::string::npos);

  // shards in separate folders (one per machine), merged: the same report as one process
  {
    StudyRequest shard = r;
    shard.num_shards = 2;
    shard.report = false;
    shard.config_yaml = ToYaml(c);
    for (int i = 0; i < 2; ++i) {
      shard.shard = i;
      shard.out_dir = (dir / ("shard" + std::to_string(i))).string();
      RunStudy(c, shard);
    }
    StudyRequest m = r;
    m.out_dir = (dir / "merged").string();
    m.config_yaml = shard.config_yaml;
    const std::vector<std::string> parts = {(dir / "shard0").string(), (dir / "shard1").string()};
    const StudyOutcome merged = MergeStudy(c, parts, m);
    // (as text: a NaN standard error is written as null but compares unequal to itself)
    EXPECT_EQ(merged.summary["policies"].dump(), paper.summary["policies"].dump());
    EXPECT_EQ(merged.summary["paper_statistics"].dump(), paper.summary["paper_statistics"].dump());
    EXPECT_EQ(merged.headline, paper.headline);
    // one shard alone is not the whole study; another config is not this study
    m.out_dir = (dir / "merged_half").string();
    EXPECT_NE(ErrorOf([&] { MergeStudy(c, {parts[0]}, m); }).find("trials are in none of"),
              std::string::npos);
    ProjectConfig other = c;
    other.policy.g2p.lead_steps = 1;
    m.config_yaml = ToYaml(other);
    EXPECT_NE(ErrorOf([&] { MergeStudy(other, parts, m); }).find("another config"),
              std::string::npos);
  }

  c.study.checkpoint = "epoch_003.pt";
  EXPECT_NE(ErrorOf([&] { c.study.Validate(); }).find("checkpoint must be best.pt or last.pt"),
            std::string::npos);
  fs::remove_all(dir);
}

// a multi-gesture network with answer heads: every trial names the answer it latched (none when
// nothing was), the summary counts them per case, and the report adds their matrix
TEST(Study, AnswerHeadsNameTheLatchedAnswer) {
  const fs::path dir =
      fs::temp_directory_path() / ("g2p_study_answers_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ProjectConfig c =
      LoadConfig<ProjectConfig>(std::string(G2P_SOURCE_DIR) + "/configs/demo.yaml");
  c.study.participants = 2;
  c.study.g2p_trials = Trials(1, 0, 0, 0, 1);
  c.study.workers = 1;
  c.study.replay_participants = 0;
  c.study.checkpoint = "last.pt";
  c.policy.max_episode_s = 3;
  // an untrained net with answer heads (what it latches, if anything, is its random head's;
  // the latch itself is tested in tests/policy)
  model::NetConfig net = c.train.net;
  net.image_size = c.sim.camera.resolution;
  net.grid_size = c.sim.occupancy.size;
  net.gesture_classes = 5;
  net.answer_heads = true;
  fs::create_directories(dir / "runs" / "all");
  model::WriteRandomCheckpoint((dir / "runs" / "all" / "last.pt").string(), net, 3);
  StudyRequest r;
  r.models_dir = (dir / "runs").string();
  r.out_dir = (dir / "report").string();
  r.policies = {"g2p_all", "mpc"};
  r.progress = false;
  c.study.mpc_trials = Trials(1, 0, 0, 0, 0);
  const StudyOutcome out = RunStudy(c, r);
  EXPECT_EQ(out.trials, 2 * 3);
  for (const auto& [i, t] : ReadTrialResults(r.out_dir)) {
    // a none trial names the motion the person made instead of a gesture; a gesture trial not
    if (t.at("gesture") == "none")
      EXPECT_NO_THROW(sim::ParseDistractor(t.at("distractor").get<std::string>())) << t.dump();
    else
      EXPECT_FALSE(t.contains("distractor")) << t.dump();
    if (t.at("policy") == "mpc") {
      EXPECT_FALSE(t.contains("latched")) << "only a policy with answer heads latches";
      EXPECT_FALSE(t.contains("head"));
      continue;
    }
    // the gesture head's reading at every prediction: one probability per class, summing to 1
    const auto& head = t.at("head");
    const size_t n = head.at("t").size();
    EXPECT_GE(n, 2u) << "3 s, one prediction every k steps (the demo's period)";
    for (size_t k = 0; k < n; ++k) {
      double sum = 0;
      for (const char* g : {"none", "circle", "follow", "left", "right"})
        sum += head.at(g).at(k).get<double>();
      EXPECT_NEAR(sum, 1.0, 0.01) << "prediction " << k;
    }
    ASSERT_TRUE(t.contains("latched")) << t.dump();
    const std::string a = t.at("latched").at("answer");
    EXPECT_TRUE(FindGesture(a) != nullptr) << a;
    const double at = t.at("latched").at("t_s");
    EXPECT_TRUE(a == "none" ? at < 0 : at >= 0 && at <= 3.0) << a << " at " << at;
  }
  const auto& pol = out.summary["policies"];
  for (const char* g : {"circle", "none"}) {
    ASSERT_TRUE(pol["g2p_all"][g].contains("latched")) << pol["g2p_all"][g].dump();
    int n = 0;
    for (const auto& [a, k] : pol["g2p_all"][g]["latched"].items()) n += k.get<int>();
    EXPECT_EQ(n, 2) << "every trial counted once";
  }
  EXPECT_FALSE(pol["mpc"]["circle"].contains("latched"));
  const std::string readme = ReadFile((dir / "report" / "README.md").string());
  EXPECT_NE(readme.find("the answer it latched"), std::string::npos);
  EXPECT_NE(readme.find("gesture (rows) / answer latched"), std::string::npos);
  // the gesture head over time: a figure for the policy with answer heads, none for the MPC
  EXPECT_TRUE(fs::exists(dir / "report" / "figures" / "head_g2p_all.png"));
  EXPECT_NE(readme.find("figures/head_g2p_all.png"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "report" / "figures" / "head_mpc.png"));
  fs::remove_all(dir);
}

// the fifth case: a person who does not gesture. Every trial says which answer it gave, the
// summary counts them per case (the confusion matrix), and the report shows the matrices
TEST(Study, NoneTrialsAndTheAnswersGiven) {
  const fs::path dir = fs::temp_directory_path() / ("g2p_study_none_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ProjectConfig c =
      LoadConfig<ProjectConfig>(std::string(G2P_SOURCE_DIR) + "/configs/demo.yaml");
  c.study.participants = 2;
  c.study.mpc_trials = Trials(1, 0, 0, 0, 1);
  c.study.expert_trials = Trials(0, 0, 0, 0, 1);
  c.study.workers = 1;
  c.study.replay_participants = 0;
  c.study.pool = "hard";
  StudyRequest r;
  r.out_dir = (dir / "report").string();
  r.policies = {"mpc", "expert"};
  r.progress = false;
  const StudyOutcome out = RunStudy(c, r);
  EXPECT_EQ(out.trials, 2 * 3);
  const auto& pol = out.summary["policies"];
  for (const char* f : {"mpc", "expert"}) {
    ASSERT_TRUE(pol[f].contains("none")) << pol.dump();
    EXPECT_EQ(pol[f]["none"]["trials"].get<int>(), 2);
    // the plain crossing is the right answer when nobody gestures: both drive it
    EXPECT_EQ(pol[f]["none"]["correct_rate"].get<double>(), 1.0) << f;
    EXPECT_EQ(pol[f]["none"]["answers"]["none"].get<int>(), 2) << pol[f]["none"].dump();
  }
  // the MPC does not answer the circle: it passes on one side, which the matrix names
  const auto& circle = pol["mpc"]["circle"]["answers"];
  EXPECT_EQ(circle["circle"].get<int>(), 0);
  EXPECT_EQ(circle["left"].get<int>() + circle["right"].get<int>(), 2) << circle.dump();
  int sum = 0;
  for (const auto& [a, n] : circle.items()) sum += n.get<int>();
  EXPECT_EQ(sum, 2);
  for (const auto& [i, t] : ReadTrialResults(r.out_dir)) EXPECT_TRUE(t.contains("answer"));
  const std::string readme = ReadFile((dir / "report" / "README.md").string());
  EXPECT_NE(readme.find("## Answers given (confusion matrices)"), std::string::npos);
  EXPECT_NE(readme.find("hard pool"), std::string::npos);
  EXPECT_EQ(readme.find("## Bystanders"), std::string::npos);  // none without bystanders
  EXPECT_FALSE(fs::exists(dir / "report" / "figures" / "bars_bystander_min_clearance_m.png"));
  // the paper's tables keep the paper's four gestures
  const size_t table1 = readme.find("## Table I");
  ASSERT_NE(table1, std::string::npos);
  EXPECT_EQ(readme.substr(table1, readme.find("\n## ", table1 + 5) - table1).find("| none"),
            std::string::npos);
  fs::remove_all(dir);
}

// a report folder of another config or plan is refused naming what differs (study.workers may
// change), the same config resumes, --overwrite removes the old study, and a second writer is
// told who holds the folder
TEST(Study, BystandersInEveryTrialAndTheirTable) {
  const fs::path dir = fs::temp_directory_path() / ("g2p_study_by_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ProjectConfig c =
      LoadConfig<ProjectConfig>(std::string(G2P_SOURCE_DIR) + "/configs/demo.yaml");
  c.study.participants = 2;
  c.study.mpc_trials = Trials(0, 0, 1, 0, 1);
  c.study.expert_trials = Trials(0, 0, 0, 0, 0);
  c.study.workers = 1;
  c.study.replay_participants = 0;
  c.scenario.bystanders.count = 2;
  StudyRequest r;
  r.out_dir = (dir / "report").string();
  r.policies = {"mpc"};
  r.progress = false;
  const StudyOutcome out = RunStudy(c, r);
  EXPECT_EQ(out.trials, 4);
  for (const auto& [i, t] : ReadTrialResults(r.out_dir)) {
    ASSERT_TRUE(t["metrics"].contains("bystanders")) << t.dump();
    EXPECT_EQ(t["metrics"]["bystanders"].size(), 2u);
    EXPECT_TRUE(t["verdict"].contains("bystander_collisions"));
  }
  const auto& left = out.summary["policies"]["mpc"]["left"];
  ASSERT_TRUE(left.contains("bystanders")) << left.dump();
  EXPECT_EQ(left["bystanders"]["trials"].get<int>(), 2);
  EXPECT_LE(left["bystanders"]["min_clearance_m_min"].get<double>(),
            left["bystanders"]["min_clearance_m_mean"].get<double>());
  const std::string readme = ReadFile((dir / "report" / "README.md").string());
  EXPECT_NE(readme.find("## Bystanders"), std::string::npos);
  EXPECT_NE(readme.find("| MPC | left | 2 |"), std::string::npos) << readme.substr(0, 3000);
  for (const char* f : {"bars_bystander_min_clearance_m.png", "bars_bystander_time_within_12_s.png"})
    EXPECT_TRUE(fs::exists(dir / "report" / "figures" / f)) << f;
  fs::remove_all(dir);
}

TEST(Study, TheReportFolderOfAnotherConfigOrPlanIsRefused) {
  const fs::path dir =
      fs::temp_directory_path() / ("g2p_study_guard_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ProjectConfig c = LoadConfig<ProjectConfig>(std::string(G2P_SOURCE_DIR) + "/configs/demo.yaml");
  c.study.participants = 2;
  c.study.workers = 1;
  StudyRequest r;
  r.out_dir = (dir / "report").string();
  r.policies = {"mpc"};
  r.config_yaml = ToYaml(c);
  const std::vector<TrialSpec> plan = MakeTrials(c.study, r.policies);
  ASSERT_FALSE(plan.empty());
  // the folder as a run of this study leaves it: its config and one finished trial
  fs::create_directories(dir / "report" / "trials");
  WriteFileAtomic((dir / "report" / "config.yaml").string(), r.config_yaml);
  const nlohmann::json trial = {{"index", 0},
                                {"policy", plan[0].policy},
                                {"gesture", std::string(sim::GestureName(plan[0].gesture))},
                                {"participant", plan[0].participant},
                                {"trial", plan[0].trial},
                                {"seed", plan[0].seed}};
  WriteFileAtomic((dir / "report" / "trials" / "shard_0.jsonl").string(), trial.dump() + "\n");
  {
    const auto lock = GuardStudyFolder(r, plan);
    EXPECT_NE(ErrorOf([&] { GuardStudyFolder(r, plan); })
                  .find(r.out_dir + " is in use by PID " + std::to_string(::getpid())),
              std::string::npos);
  }
  StudyRequest workers = r;
  ProjectConfig more = c;
  more.study.workers = 4;
  workers.config_yaml = ToYaml(more);
  EXPECT_EQ(ErrorOf([&] { GuardStudyFolder(workers, plan); }), "<no error>");
  StudyRequest other = r;
  ProjectConfig lead = c;
  lead.policy.g2p.lead_steps += 1;
  other.config_yaml = ToYaml(lead);
  std::string e = ErrorOf([&] { GuardStudyFolder(other, plan); });
  EXPECT_NE(e.find(r.out_dir + " holds a study of another config (policy.g2p.lead_steps: "),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("pass --overwrite"), std::string::npos) << e;
  e = ErrorOf([&] { GuardStudyFolder(r, MakeTrials(c.study, {"expert"})); });
  EXPECT_NE(e.find("holds trials of another plan (trial 0 is mpc/"), std::string::npos) << e;
  EXPECT_NE(e.find(", expert/"), std::string::npos) << e;
  other.overwrite = true;
  GuardStudyFolder(other, plan);
  EXPECT_FALSE(fs::exists(dir / "report" / "trials"));
  EXPECT_FALSE(fs::exists(dir / "report" / "config.yaml"));
  EXPECT_FALSE(fs::exists(dir / "report" / ".lock"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace g2p::eval
