#pragma once
/// The simulated study room as a Gymnasium-like environment.
///
///   sim::World world = sim::World::Create(config);           // model + renderer, built once
///   sim::Scenario sc = sim::MakeScenario(scenario_config, config.room, Gesture::kLeft, 3,
///                                        Pool::kTrain, seed);
///   const sim::Observation& obs = world.Reset(sc, seed);
///   while (...) { const Observation& o = world.Step(cmd, &info); }
///
/// Observation holds only what a robot has (camera image, egocentric occupancy grid, pose, goal,
/// measured velocity, time); StepInfo holds the privileged truth for experts and metrics.
/// Step() is allocation-free after its first call: the returned reference points into the
/// World and stays valid until the next Step/Reset (copy what you keep).
/// Bad scenarios or configs throw g2p::Error; Step never throws for a bad command (a non-finite
/// command is treated as a stop).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "g2p/core/channel.h"
#include "g2p/core/pose2.h"
#include "g2p/grid/occupancy_grid.h"
#include "g2p/sim/config.h"
#include "g2p/sim/person.h"
#include "g2p/sim/scene.h"

namespace g2p::sim {

/// What the robot observes after a Reset or Step.
///
/// `occupancy` is egocentric, built from this step's scan: the robot (base_link) sits at the
/// grid centre and faces "up". Layout (nav_msgs conventions, origin given in the ROBOT frame):
///   origin = Pose2(-size*res/2, +size*res/2, -pi/2), so
///   cell index cy (row of data(), index = cy*size + cx) grows along robot +x (forward), and
///   cell index cx (column) grows along robot -y (to the robot's right);
///   robot point (x, y) -> cx = floor((size*res/2 - y)/res), cy = floor((size*res/2 + x)/res).
/// Drawn as a map (map_server: highest cy on the top image row, see OccupancyImage) the robot's
/// heading points up and its left is image left. Values: 0 free (along a beam), 100 occupied
/// (beam end), -1 unknown.
struct Observation {
  int64_t step = 0;               // 0 after Reset
  double t = 0.0;                 // s since Reset
  Pose2 pose;                     // X_WR, world frame
  Eigen::Vector2d goal = Eigen::Vector2d::Zero();  // world frame
  Twist velocity;                 // measured (achieved) v, w
  int image_size = 0;             // image is image_size x image_size (0 when the camera is off)
  std::vector<uint8_t> rgb;       // H*W*3, row 0 = top, interleaved RGB
  double frame_t = 0.0;           // s, capture time of rgb (older than t when frames drop)
  grid::OccupancyGrid occupancy;  // egocentric, see above
  double lidar_valid = 1.0;       // fraction of this scan's beams with a valid reading
  std::vector<Channel> channels;  // the low-dimensional sensors of sim.sensors (none by default)
};

/// A bystander's truth after a Reset or Step (the first StepInfo::num_bystanders entries).
struct BystanderInfo {
  Pose2 X_WH;                                            // body frame (x = facing)
  Eigen::Vector2d velocity_W = Eigen::Vector2d::Zero();  // m/s, world frame
  double clearance = 0.0;   // m, robot base footprint to their nearest body part (0: contact)
  bool collision = false;   // footprints overlap
};

/// Privileged truth after a Reset or Step (for experts, judges and metrics). Allocation-free.
struct StepInfo {
  int64_t step = 0;
  double t = 0.0;
  Pose2 X_WR;                     // robot pose (same as Observation::pose)
  Twist robot_velocity;           // achieved (v, w)
  Pose2 X_WH;                     // person body frame (x forward = facing, y = person's left)
  Eigen::Vector2d person_velocity_W = Eigen::Vector2d::Zero();  // m/s, world frame
  std::array<Eigen::Vector3d, kNumKeypoints> keypoints_W;        // joints and hands, world frame
  Gesture gesture = Gesture::kNone;
  Distractor distractor = Distractor::kNone;
  GesturePhase phase = GesturePhase::kNotStarted;
  double robot_moving_t = -1.0;   // s when the robot first moved (-1: not yet)
  double gesture_onset_t = -1.0;  // s when the gesture (or distractor) starts (-1: not yet known)
  double person_clearance = 0.0;  // m, robot base footprint to the nearest body part (0: contact)
  double static_clearance = 0.0;  // m, robot base footprint to walls/obstacles (0: contact)
  int nearest_obstacle = -1;      // index into World::layout().obstacles
  bool collision_person = false;  // footprints overlap
  bool collision_static = false;
  bool collision_bystander = false;  // the robot touches a bystander
  bool collision = false;         // any of the above
  int num_bystanders = 0;         // Scenario::bystanders.size()
  std::array<BystanderInfo, kMaxBystanders> bystanders{};
  bool ever_collided = false;     // any collision since Reset
  double goal_distance = 0.0;     // m from the robot centre to the goal
  bool at_goal = false;           // within Scenario::goal_radius
  // follow: the end region the person walks to (radius 0 for other gestures)
  Eigen::Vector2d end_region_centre = Eigen::Vector2d::Zero();
  double end_region_radius = 0.0;
  bool person_in_end_region = false;
  bool robot_in_end_region = false;
};

enum class BystanderKind { kWalker = 0, kStanding, kPair, kGestureAway };
std::string_view BystanderKindName(BystanderKind k);
/// "walker" | "standing" | "pair" | "gesture_away"; throws g2p::Error otherwise.
BystanderKind ParseBystanderKind(std::string_view name);

/// A person in the room besides the gesturing one (scenario.bystanders; see BystanderConfig).
struct Bystander {
  BystanderKind kind = BystanderKind::kStanding;
  ParticipantStyle style;
  Pose2 pose;                     // X_WH at t = 0
  // walker: walks from `pose` to b, then back and forth between a and b at `speed`
  Eigen::Vector2d a = Eigen::Vector2d::Zero(), b = Eigen::Vector2d::Zero();
  double speed = 1.1;             // m/s
  // gesture_away: the gesture made at someone else, first at `first_onset_s`, then every
  // `period_s` (the person faces away from the robot's start)
  Gesture gesture = Gesture::kNone;
  double first_onset_s = 2.0, period_s = 7.0;
};

/// One episode's setup.
struct Scenario {
  RoomConfig room;                // the World rebuilds its model when this differs from the last
  Pose2 start;                    // X_WR at t = 0
  Eigen::Vector2d goal = Eigen::Vector2d::Zero();
  double goal_radius = 0.5;       // m
  Pose2 person;                   // X_WH at t = 0; faces the start
  Gesture gesture = Gesture::kNone;
  Distractor distractor = Distractor::kNone;
  int participant_id = 0;
  Pool pool = Pool::kTrain;
  ParticipantStyle style;         // DrawParticipant(participant_id, pool) unless edited
  Eigen::Vector2d follow_end = Eigen::Vector2d::Zero();  // end region centre (world)
  double follow_end_radius = 0.8; // m
  std::vector<Bystander> bystanders;  // at most kMaxBystanders
};

/// A scenario drawn from `config` ranges for one gesture and participant: person near the room
/// centre facing the start, start and goal on opposite sides (start at -x, goal at +x of the
/// person), follow end region along person -> goal shifted to the person's original left.
/// `gesture == kNone` gets a distractor with config.distractor_probability. The bystanders of
/// config.bystanders come from their own stream (a scenario without them is unchanged). Same
/// arguments -> same scenario. Throws g2p::Error on bad config values or an invalid participant id.
Scenario MakeScenario(const ScenarioConfig& config, const RoomConfig& room, Gesture gesture,
                      int participant_id, Pool pool, uint64_t seed);

/// Checks a scenario against its room: start footprint, goal and person inside the floor and
/// clear of walls/obstacles, finite values, valid style. Throws g2p::Error naming the field.
void ValidateScenario(const Scenario& scenario, const RobotConfig& robot,
                      const SceneLayout& layout);

/// Per-stage wall time of the last Step (ms), and the process CPU time the Step used (all
/// threads, including the software rasterizer's), which is less sensitive to a busy machine.
struct StepTimings {
  double total_ms = 0, person_ms = 0, kinematics_ms = 0, lidar_ms = 0, occupancy_ms = 0,
         render_ms = 0, info_ms = 0, cpu_ms = 0;
};

class World {
 public:
  /// Validates the config, builds the default room's model and the EGL/MuJoCo renderer (when the
  /// camera is enabled). Installs MuJoCo error/warning handlers that throw g2p::Error / log, so
  /// no MuJoCo error can wait for a key press. Throws g2p::Error on any problem.
  static World Create(const SimConfig& config);
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  ~World();

  /// Starts an episode. Validates the scenario (g2p::Error on a bad one), rebuilds the model only
  /// when scenario.room differs from the current room, seeds the noise streams from `seed`.
  const Observation& Reset(const Scenario& scenario, uint64_t seed);
  /// Advances dt: robot kinematics (limits, acceleration, noise), person animation, sensors.
  const Observation& Step(const Twist& command, StepInfo* info = nullptr);
  /// Changes sim.robot's actuation noise (std of the achieved v in m/s and w in rad/s) from the
  /// next Step on; the noise streams are drawn either way, so they stay aligned. Throws g2p::Error
  /// on a negative or non-finite value.
  void SetActuationNoise(double v_std, double w_std);

  const Observation& observation() const;
  const StepInfo& info() const;
  const StepTimings& timings() const;
  const SimConfig& config() const;
  const Scenario& scenario() const;
  const SceneLayout& layout() const;
  const PersonAnimator& person() const;
  /// Bystander i's pose of this step (0 <= i < Scenario::bystanders.size(); g2p::Error else).
  const PersonPose& bystander_pose(int i) const;
  /// LiDAR ranges of the last scan, plane-major ([plane * beams + beam]); < 0 = no return.
  const std::vector<double>& ranges() const;
  /// The MJCF text of the current model.
  const std::string& scene_xml() const;

 private:
  struct Impl;
  explicit World(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Installs the MuJoCo error handler (throws g2p::Error "MuJoCo error: ...") and the warning
/// handler (logs). Idempotent; World::Create calls it.
void InstallMujocoHandlers();

}  // namespace g2p::sim
