#pragma once
/// Pictures of the simulated room, and the `gesture2path sim` demo run.

#include <string>
#include <vector>

#include "g2p/core/canvas.h"
#include "g2p/core/pose2.h"
#include "g2p/sim/world.h"

namespace g2p::sim {

/// The observation's camera image (image_size x image_size RGB; empty when the camera is off).
Image CameraImage(const Observation& obs);

/// The room from above: floor, 1 m grid, static obstacles (after canvas->SetView). Every top-down
/// figure (sim, run, study) starts with it.
void DrawRoom(Canvas* canvas, const SceneLayout& layout);

/// A top-down picture of an episode: floor and obstacles, start (red) and goal region (blue), the
/// robot's track and final footprint, the person's track and body footprint (black), and the
/// follow end region (dashed), and each bystander's track (teal) with their body, facing and kind
/// where they ended. Written as PNG to `path`.
void DrawTopDown(const SceneLayout& layout, const Scenario& scenario, const RobotConfig& robot,
                 const std::vector<Pose2>& robot_track, const std::vector<Pose2>& person_track,
                 const std::array<Footprint, kNumSegments>* person_footprint,
                 const std::string& path,
                 const std::vector<std::vector<Pose2>>& bystander_tracks = {});

struct DemoOptions {
  std::string out_dir;            // required; created when missing
  Gesture gesture = Gesture::kLeft;
  int participant = 0;
  Pool pool = Pool::kTrain;
  uint64_t seed = 1;
  int steps = 0;                  // 0: until the goal is reached (at most 400 steps)
  double speed = 0.6;             // m/s, the constant forward command
  double pass_offset = 1.6;       // m, via point beside the person (on the robot's right)
  int upscale = 4;                // contact sheet magnification
};

struct DemoResult {
  int steps = 0;
  std::string frames_dir, contact_sheet, top_down;
  std::string drive_sheet;  // with bystanders: 8 camera frames above their occupancy grids
  bool collided = false;
  bool reached_goal = false;
};

/// Drives the robot at a constant speed toward a via point beside the person, then to the goal
/// (simple proportional heading, no MPC), and writes per-step camera frames and occupancy grids
/// (frames/cam_NNNN.png, frames/occ_NNNN.png), a contact sheet of the gesture as the robot sees it
/// (gesture_sheet.png), a top-down picture (top_down.png) and the resolved config (sim.yaml).
DemoResult RunSimDemo(const SimConfig& sim, const ScenarioConfig& scenario,
                      const DemoOptions& options);

/// Participants 0..count-1 of `pool` (drawn from scenario.participants.<pool>) performing
/// `gesture`, each as the robot's camera sees them halfway through the held pose (the robot
/// creeping forward at 0.3 m/s from its start), upscaled and tiled 8 to a row: who a pool's
/// people are, at the network's resolution (`gesture2path sim --pool-sheet N`).
Image PoolSheet(const SimConfig& sim, const ScenarioConfig& scenario, Gesture gesture, Pool pool,
                int count, uint64_t seed, int upscale = 3);

}  // namespace g2p::sim
