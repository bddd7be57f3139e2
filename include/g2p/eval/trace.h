#pragma once
/// What happened in one episode, step by step, for people to look at: an MCAP log in Foxglove's
/// schemas (opens in Foxglove or Lichtblick without setup) and the compact JSON of the browser
/// replay viewer (`replay.html`).
///
///   eval::EpisodeTrace trace(world, {.frame_stride = 1});
///   policy::EpisodeOptions options;
///   options.on_step = trace.Recorder();
///   auto log = policy::RunEpisode(world, policy, scenario, seed, options);
///   trace.Finish(log, measured.verdict, measured.metrics);
///   eval::WriteMcap(trace, "episode.mcap");
///   eval::WriteReplayHtml("replay.html", {eval::ReplayJson(trace)}, "title");
///
/// MCAP channels (message encoding JSON, schema encoding jsonschema; times are simulation time):
///   /camera/image        foxglove.CompressedImage  (PNG; frame "camera")
///   /occupancy           foxglove.Grid             (the egocentric LiDAR grid, int8 field
///                                                   "occupancy": 0 free, 100 occupied, -1
///                                                   unknown, as nav_msgs; frame "base_link")
///   /scene               foxglove.SceneUpdate      (room, robot footprint, person skeleton, goal)
///   /prediction          foxglove.PosesInFrame     (the network's predicted positions; frame "map")
///   /mpc/plan            foxglove.PosesInFrame     (the MPC's planned horizon; frame "map")
///   /tf                  foxglove.FrameTransforms  (map -> base_link -> camera)
///   /status              gesture2path.Status       (policy status, gesture phase, clearances)
///   /events              foxglove.Log              (the judge's events: onset, commit, contact,
///                                                   goal, verdict)

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "g2p/core/canvas.h"
#include "g2p/eval/metrics.h"
#include "g2p/policy/episode.h"

namespace g2p::eval {

struct TraceOptions {
  int frame_stride = 1;  // keep every n-th camera frame and occupancy grid (0: none)
  int pose_stride = 1;   // keep every n-th step's poses, skeleton and plans
};

struct TraceEvent {
  double t = 0.0;
  std::string kind;  // "onset" | "phase" | "commit" | "contact" | "fallback" | "goal" | "verdict"
  std::string text;
};

/// One recorded step.
struct TraceStep {
  double t = 0.0;
  Pose2 robot, person;
  Twist command, velocity;
  std::array<Eigen::Vector3d, sim::kNumKeypoints> keypoints;  // world frame
  Eigen::Vector2d target_W = Eigen::Vector2d::Zero();
  std::vector<Eigen::Vector2d> planned_W;  // the MPC's horizon
  std::string status;                      // "network" | "mpc" | "fallback: <reason>" | ...
  std::string phase;                       // the gesture phase
  double person_clearance = 0.0;
  bool collision = false;
  std::vector<Pose2> bystanders;           // where each bystander is (none without them)
  int frame = -1, grid = -1;               // index into frames / grids (-1: none this step)
};

class EpisodeTrace {
 public:
  EpisodeTrace(const sim::World& world, TraceOptions options = {});
  /// The hook for policy::EpisodeOptions::on_step (records into this trace; keep it alive).
  std::function<void(const sim::Observation&, const policy::StepRecord*, const sim::StepInfo&)>
  Recorder();
  void Record(const sim::Observation& obs, const policy::StepRecord* record,
              const sim::StepInfo& info);
  /// After the episode: its predictions, scenario and the judge's events (onset, commit, first
  /// contact of each collision, goal, verdict).
  void Finish(const policy::EpisodeLog& log, const judge::Verdict& verdict,
              const EpisodeMetrics& metrics);

  std::string title;  // "mpc / left / participant 0 / trial 0" (set by the caller)
  // policy, gesture, participant, trial, seed (set by the caller)
  nlohmann::ordered_json info = nlohmann::ordered_json::object();
  std::vector<TraceStep> steps;
  std::vector<Image> frames;                // camera (RGB)
  std::vector<grid::OccupancyGrid> grids;   // the egocentric occupancy (nav_msgs values)
  std::vector<double> frame_t;
  std::vector<policy::Prediction> predictions;
  std::vector<TraceEvent> events;
  sim::Scenario scenario;
  sim::SceneLayout layout;
  RobotDescription robot;
  sim::CameraConfig camera;
  bool passed = false;
  std::string verdict;

 private:
  TraceOptions options_;
  size_t count_ = 0;
  std::string last_status_, last_phase_;  // of the previous step (recorded or not)
  bool last_collision_ = false;
};

/// The trace as an MCAP file (zstd chunks, summary, chunk indexes). Throws g2p::Error naming the
/// path when it cannot be written (a missing folder is created; a full disk leaves no file).
void WriteMcap(const EpisodeTrace& trace, const std::string& path);

/// The trace in the replay viewer's compact form (poses in mm, frames as PNG data).
nlohmann::ordered_json ReplayJson(const EpisodeTrace& trace);

/// A self-contained replay viewer (one HTML file, no network) of `trials` (ReplayJson objects).
void WriteReplayHtml(const std::string& path, const std::vector<nlohmann::ordered_json>& trials,
                     const std::string& title);

/// The viewer of every trial in `replay_dir` (*.json written from ReplayJson, ordered by their
/// "index"): returns the bytes written to `html_path`, 0 (and no file) when the folder holds none.
/// Throws g2p::Error naming a file that is not a replay trial.
size_t WriteReplayFromFolder(const std::string& replay_dir, const std::string& html_path,
                             const std::string& title);

}  // namespace g2p::eval
