#pragma once
/// The privileged truth of one episode, recorded step by step for the judge (and figures).
///
///   expert::TruthRecorder truth;
///   truth.Add(world.info());                // after Reset and after every Step
///   judge::Verdict v = judge::Judge(truth.JudgeInputFor(world.scenario(), world.layout(),
///                                                        world.config().robot));

#include <vector>

#include "g2p/core/pose2.h"
#include "g2p/judge/judge.h"
#include "g2p/sim/world.h"

namespace g2p::expert {

/// The scene part of a judge input: the robot disc circumscribing the base, the person disc of
/// `person_radius_m`, the floor as the room box and the circular obstacles.
void SetJudgeScene(const sim::SceneLayout& layout, const sim::RobotConfig& robot,
                   double person_radius_m, judge::JudgeInput* in);

class TruthRecorder {
 public:
  void Clear();
  /// Appends one step's truth (allocation-free once capacity is reached).
  void Add(const sim::StepInfo& info);
  void Reserve(size_t steps);

  int64_t size() const { return int64_t(t_.size()); }
  const std::vector<double>& t() const { return t_; }
  const std::vector<Pose2>& robot() const { return robot_; }
  const std::vector<Pose2>& person() const { return person_; }
  /// The bystanders' tracks, one per bystander, at the times of t().
  const std::vector<std::vector<Pose2>>& bystanders() const { return bystanders_; }
  bool ever_collided() const { return ever_collided_; }
  double gesture_onset_t() const { return onset_; }

  /// The judge's input: the recorded tracks (the bystanders' too), the scenario's
  /// start/goal/gesture, the person disc (radius `person_radius_m`, the bystanders' alike), the robot disc circumscribing the base, the floor as the room
  /// box and the circular obstacles. gesture_start_s = the recorded onset (0 when none).
  judge::JudgeInput JudgeInputFor(const sim::Scenario& scenario, const sim::SceneLayout& layout,
                                  const sim::RobotConfig& robot,
                                  double person_radius_m = 0.25) const;

 private:
  std::vector<double> t_;
  std::vector<Pose2> robot_, person_;
  std::vector<std::vector<Pose2>> bystanders_;
  bool ever_collided_ = false;
  double onset_ = -1.0;
};

}  // namespace g2p::expert
