#pragma once
/// Configuration of the simulated study room (`sim:` section of a run config).
///
/// Frames follow REP-103 (x forward, y left, z up, SI units). The room is centred on the world
/// origin: its floor spans x in [-width/2, width/2] and y in [-depth/2, depth/2]. Every struct has
/// in-class defaults and a Visit list (see g2p/core/config.h); Validate() throws g2p::Error with a
/// message naming the field.

#include <array>
#include <string>
#include <vector>

#include "g2p/core/error.h"
#include "g2p/core/robot.h"

namespace g2p::sim {

/// The most bystanders a scene holds (their mocap bodies are made per scene).
inline constexpr int kMaxBystanders = 6;

/// A round pillar standing on the floor (world frame, metres).
struct PillarConfig {
  double x = 0.0, y = 0.0;
  double radius = 0.25;
  double height = 3.0;
  template <class V>
  void Visit(V& v) {
    v("x", x, "centre x in the world frame, m");
    v("y", y, "centre y in the world frame, m");
    v("radius", radius, "m, > 0");
    v("height", height, "m, > 0");
  }
  void Validate() const {
    Require(radius > 0 && height > 0, "pillar radius and height must be > 0 (got {}, {})", radius,
            height);
  }
  bool operator==(const PillarConfig&) const = default;
};

/// A table: a box-shaped top on four legs (the LiDAR sees the legs, the camera the whole table).
struct TableConfig {
  double x = 0.0, y = 0.0, yaw_deg = 0.0;
  double length = 1.2, width = 0.7, height = 0.75;
  template <class V>
  void Visit(V& v) {
    v("x", x, "centre x in the world frame, m");
    v("y", y, "centre y in the world frame, m");
    v("yaw_deg", yaw_deg, "rotation about z, degrees");
    v("length", length, "size along the table's x, m, > 0");
    v("width", width, "size along the table's y, m, > 0");
    v("height", height, "top height, m, > 0");
  }
  void Validate() const {
    Require(length > 0 && width > 0 && height > 0,
            "table length, width and height must be > 0 (got {}, {}, {})", length, width, height);
  }
  bool operator==(const TableConfig&) const = default;
};

/// The room: an open atrium with four walls, or walls extruded from a map_server map.
struct RoomConfig {
  double width = 12.0;           // m along world x (the robot crosses along x)
  double depth = 9.0;            // m along world y
  double wall_height = 3.0;      // m; tall enough that the camera rarely sees over it
  double wall_thickness = 0.2;   // m, walls stand outside the floor rectangle
  double floor_tile = 1.0;       // m, size of one checker tile of the floor texture
  std::array<double, 3> floor_rgb1 = {0.62, 0.60, 0.56};
  std::array<double, 3> floor_rgb2 = {0.52, 0.50, 0.47};
  std::array<double, 3> wall_rgb = {0.85, 0.84, 0.80};
  std::vector<PillarConfig> pillars;
  std::vector<TableConfig> tables;
  std::string map_yaml;          // when set: walls from this map_server YAML (occupied cells)
  int map_occupied_threshold = 65;  // cells >= this become wall blocks

  template <class V>
  void Visit(V& v) {
    v("width", width, "room size along world x, m (> 0)");
    v("depth", depth, "room size along world y, m (> 0)");
    v("wall_height", wall_height, "m (> 0)");
    v("wall_thickness", wall_thickness, "m (> 0)");
    v("floor_tile", floor_tile, "checker tile size, m (> 0)");
    v("floor_rgb1", floor_rgb1, "floor checker colour 1, [0,1]^3");
    v("floor_rgb2", floor_rgb2, "floor checker colour 2, [0,1]^3");
    v("wall_rgb", wall_rgb, "wall colour, [0,1]^3");
    v("pillars", pillars, "list of {x, y, radius, height}");
    v("tables", tables, "list of {x, y, yaw_deg, length, width, height}");
    v("map_yaml", map_yaml, "map_server YAML; when set its occupied cells become the walls");
    v("map_occupied_threshold", map_occupied_threshold, "occupancy (0-100) that counts as wall");
  }
  void Validate() const;
  bool operator==(const RoomConfig&) const = default;
};

/// The robot: its description (g2p/core/robot.h: base, limits, control period, shared with the
/// MPC and the judge) and what only the simulator adds: actuation noise and looks.
struct RobotConfig : RobotDescription {
  double noise_v_std = 0.0;       // m/s, Gaussian actuation noise on the achieved v
  double noise_w_std = 0.0;       // rad/s, Gaussian actuation noise on the achieved w
  double moving_threshold = 0.05; // m/s: the robot "has started moving" above this speed
  std::array<double, 3> rgb = {0.20, 0.22, 0.25};

  template <class V>
  void Visit(V& v) {
    RobotDescription::Visit(v);
    v("noise_v_std", noise_v_std, "actuation noise on v, m/s");
    v("noise_w_std", noise_w_std, "actuation noise on w, rad/s");
    v("moving_threshold", moving_threshold, "speed at which the robot counts as moving, m/s");
    v("rgb", rgb, "base colour");
  }
  void Validate() const;
};

/// The head camera: square images rendered offscreen (EGL), row 0 = top.
/// Injected camera faults (a robustness test; none by default): bursts start at `rate_hz` (a
/// Poisson process, drawn from the episode seed's "sim.camera_faults" stream), last a uniform
/// time in `duration_s`, and are one of `kinds`, picked uniformly:
///   drop   no new frame arrives: the observation keeps the last frame and its frame_t;
///   freeze the driver repeats the last image with fresh time stamps (frame_t advances);
///   black  the frames are all zero (a covered lens or a failed exposure), stamps fresh.
struct CameraFaultsConfig {
  double rate_hz = 0.0;                       // bursts per second; 0: no faults
  std::array<double, 2> duration_s = {0.3, 1.5};  // [lo, hi] of a burst's length
  std::vector<std::string> kinds = {"drop", "freeze", "black"};
  template <class V>
  void Visit(V& v) {
    v("rate_hz", rate_hz, "fault bursts per second (0: none)");
    v("duration_s", duration_s, "[lo, hi] length of a burst, s");
    v("kinds", kinds, "fault kinds drawn from: drop, freeze, black");
  }
  void Validate() const;
};

struct CameraConfig {
  bool enabled = true;           // false: no rendering (rgb stays empty), e.g. for fast experts
  int resolution = 64;           // pixels per side (paper: 256; CPU default 64)
  double height = 1.3;           // m above the floor
  double forward = 0.15;         // m ahead of the robot centre
  double fovy_deg = 50.0;        // vertical (= horizontal) field of view
  double tilt_deg = -6.0;        // pitch, negative looks down
  CameraFaultsConfig faults;     // injected faults (none by default)
  template <class V>
  void Visit(V& v) {
    v("enabled", enabled, "render the head camera");
    v("resolution", resolution, "image side in pixels (8..1024)");
    v("height", height, "camera height above the floor, m");
    v("forward", forward, "camera offset ahead of the robot centre, m");
    v("fovy_deg", fovy_deg, "field of view, degrees (1..170)");
    v("tilt_deg", tilt_deg, "pitch, degrees, negative looks down");
    v("faults", faults, "injected camera faults (robustness tests)");
  }
  void Validate() const;
};

/// The 2D LiDAR: `beams` rays by mj_ray in each scan plane, robot geoms excluded.
struct LidarConfig {
  bool enabled = true;
  int beams = 360;               // evenly spaced over 360 degrees, beam 0 along robot +x
  double range_max = 10.0;       // m; beams without a hit end here (free space only)
  double range_min = 0.05;       // m
  std::vector<double> heights = {0.45, 1.05};  // m, scan planes (legs and torso), projected to 2D
  double forward = 0.0;          // m ahead of the robot centre
  double noise_std = 0.01;       // m, Gaussian range noise
  double dropout = 0.0;          // probability that a beam is missing (invalid: unknown cells)
  template <class V>
  void Visit(V& v) {
    v("enabled", enabled, "cast the LiDAR rays");
    v("beams", beams, "beams per scan plane (> 0)");
    v("range_max", range_max, "max range, m (> range_min)");
    v("range_min", range_min, "min range, m (>= 0)");
    v("heights", heights, "scan plane heights above the floor, m (non-empty)");
    v("forward", forward, "sensor offset ahead of the robot centre, m");
    v("noise_std", noise_std, "Gaussian range noise, m");
    v("dropout", dropout, "probability that a beam is missing (its cells stay unknown)");
  }
  void Validate() const;
};

/// The egocentric occupancy grid built from the scan each step.
struct OccupancyConfig {
  int size = 256;                // cells per side
  double resolution = 0.05;      // m per cell
  template <class V>
  void Visit(V& v) {
    v("size", size, "cells per side (> 0, even)");
    v("resolution", resolution, "m per cell (> 0)");
  }
  void Validate() const;
};

/// Renderer quality: shadows and multisampling cost ~10x on the CPU renderer (off by default).
struct RenderConfig {
  bool shadows = false;
  int multisamples = 0;          // offscreen multisampling (0 = off)
  double headlight = 0.45;       // headlight diffuse intensity
  int numslices = 12;            // tessellation of round geoms; vertex work dominates at 64x64
  int numstacks = 6;
  bool skybox = true;            // gradient sky above the walls (else black)
  template <class V>
  void Visit(V& v) {
    v("shadows", shadows, "cast shadows (slow)");
    v("numslices", numslices, "slices of round geoms (MuJoCo quality.numslices, 4..64)");
    v("numstacks", numstacks, "stacks of round geoms (MuJoCo quality.numstacks, 2..64)");
    v("skybox", skybox, "draw a gradient sky");
    v("multisamples", multisamples, "offscreen multisamples, 0 = off (slow when > 0)");
    v("headlight", headlight, "headlight diffuse intensity [0,1]");
  }
  void Validate() const {
    Require(multisamples >= 0 && multisamples <= 16, "multisamples must be in [0, 16], got {}",
            multisamples);
    Require(numslices >= 4 && numslices <= 64 && numstacks >= 2 && numstacks <= 64,
            "numslices must be in [4, 64] and numstacks in [2, 64] (got {}, {})", numslices,
            numstacks);
  }
};

/// Options for the person that are not participant style.
struct PersonConfig {
  double idle_amplitude = 1.0;   // scale of idle sway and arm motion (0 = statue)
  double turn_rate_deg = 150.0;  // deg/s of the follow turn at speed 1
  // a BVH motion-capture clip (sim/bvh.h) the person plays in `none` scenarios instead of the
  // idle pose and distractors ("" = none); its units (auto | cm | m) and whether it loops
  std::string bvh;
  std::string bvh_units = "auto";
  bool bvh_loop = true;
  // a BVH clip every bystander plays (scenario.bystanders) except those who gesture away: the
  // standing ones' idle motion; walkers take its limbs and keep their walking root. Looping.
  std::string bystander_bvh;
  template <class V>
  void Visit(V& v) {
    v("idle_amplitude", idle_amplitude, "scale of idle standing motion (>= 0)");
    v("turn_rate_deg", turn_rate_deg, "turn rate of the follow turn, deg/s (> 0)");
    v("bvh", bvh, "BVH clip the person plays in `none` scenarios (\"\" = the scripted idle)");
    v("bvh_units", bvh_units, "units of the BVH clip: auto, cm or m");
    v("bvh_loop", bvh_loop, "loop the BVH clip (else hold its last frame)");
    v("bystander_bvh", bystander_bvh,
      "BVH clip the bystanders play (\"\" = scripted idle and gait; same bvh_units)");
  }
  void Validate() const {
    Require(idle_amplitude >= 0, "idle_amplitude must be >= 0, got {}", idle_amplitude);
    Require(turn_rate_deg > 0, "turn_rate_deg must be > 0, got {}", turn_rate_deg);
    Require(bvh_units == "auto" || bvh_units == "cm" || bvh_units == "m",
            "bvh_units must be auto, cm or m, got '{}'", bvh_units);
  }
};

/// Everything World::Create needs. The room here is the default; a Scenario may carry another.
struct SimConfig {
  RoomConfig room;
  RobotConfig robot;
  CameraConfig camera;
  LidarConfig lidar;
  OccupancyConfig occupancy;
  RenderConfig render;
  PersonConfig person;
  // the low-dimensional sensors by name, each an observation channel (g2p/core/channel.h):
  // recorded into datasets as obs/<name>, seen by Python, learned from when named in
  // train.net.inputs. Built in: "odometry" (the measured v, w), "heading" (the measured yaw rate
  // integrated since the episode began, unwrapped, rad: a memory of how far the robot has
  // turned), "bumper" (1 while the base is in contact). A new one is one entry in World's sensor
  // table (src/sim/world.cc).
  std::vector<std::string> sensors;
  template <class V>
  void Visit(V& v) {
    v("room", room);
    v("robot", robot);
    v("camera", camera);
    v("lidar", lidar);
    v("occupancy", occupancy);
    v("render", render);
    v("person", person);
    v("sensors", sensors,
      "observation channels to produce: odometry, heading, bumper (none by default)");
  }
  double dt() const { return robot.dt; }  // the control period: one step of the world
};

/// Randomization of scenarios (MakeScenario). Ranges are [lo, hi] drawn uniformly.
/// The ranges one pool of participants is drawn from (`scenario.participants.<pool>`; the
/// draw itself is DrawParticipant in g2p/sim/person.h). [lo, hi] ranges are uniform; lo == hi
/// fixes the value without a draw. `train` (the demonstrators) and `eval` (the held-out study
/// participants) have the same ranges and separate random streams; `hard` extends past them on
/// every axis the motion and looks have (people unlike the demonstrators).
struct ParticipantRanges {
  double height_mean = 1.72, height_sd = 0.08;           // m, normal, clamped to height
  std::array<double, 2> height = {1.55, 1.95};
  std::array<double, 2> leg_ratio = {0.95, 1.05};        // proportions relative to the average
  std::array<double, 2> arm_ratio = {0.95, 1.05};
  std::array<double, 2> shoulder_ratio = {0.92, 1.10};
  std::array<double, 2> girth = {0.95, 1.25};
  std::array<double, 2> skin = {0.0, 1.0};               // light (0) .. dark (1)
  std::array<double, 2> shirt_saturation = {0.6, 0.95};  // HSV, hue uniform
  std::array<double, 2> shirt_value = {0.5, 0.9};
  double shirt_grey_probability = 0.0;                   // an unsaturated shirt: grey .. white
  std::array<double, 2> shirt_grey_value = {0.45, 0.97};
  std::array<double, 2> onset_delay = {0.3, 1.5};        // s after the robot starts
  std::array<double, 2> duration = {2.0, 3.0};           // s, rise + hold + return
  std::array<double, 2> follow_hold = {1.7, 2.3};        // s the T is held
  std::array<double, 2> amplitude = {0.85, 1.05};        // arm elevation scale of the pose
  std::array<double, 2> reach = {1.0, 1.0};              // share of the way the arm goes (0.5: halfway)
  std::array<double, 2> speed = {0.8, 1.25};             // rise / return speed factor
  std::array<double, 2> lean_deg = {4.0, 14.0};          // sideways lean of left / right
  std::array<double, 2> walk_speed = {0.9, 1.35};        // m/s (follow)
  std::array<double, 2> arc_radius = {3.5, 6.0};         // m, the follow walk's arc
  template <class V>
  void Visit(V& v) {
    v("height_mean", height_mean, "height: mean of the normal draw, m");
    v("height_sd", height_sd, "height: standard deviation, m");
    v("height", height, "[lo, hi] height clamp, m");
    v("leg_ratio", leg_ratio, "[lo, hi] leg length relative to the average");
    v("arm_ratio", arm_ratio, "[lo, hi] arm length relative to the average");
    v("shoulder_ratio", shoulder_ratio, "[lo, hi] shoulder width relative to the average");
    v("girth", girth, "[lo, hi] limb and torso thickness factor");
    v("skin", skin, "[lo, hi] skin tone, 0 light .. 1 dark");
    v("shirt_saturation", shirt_saturation, "[lo, hi] shirt colour saturation (HSV)");
    v("shirt_value", shirt_value, "[lo, hi] shirt colour brightness (HSV)");
    v("shirt_grey_probability", shirt_grey_probability, "chance of a grey-to-white shirt");
    v("shirt_grey_value", shirt_grey_value, "[lo, hi] brightness of a grey shirt");
    v("onset_delay", onset_delay, "[lo, hi] gesture onset after the robot starts, s");
    v("duration", duration, "[lo, hi] rise + hold + return of a gesture, s");
    v("follow_hold", follow_hold, "[lo, hi] seconds the follow T is held");
    v("amplitude", amplitude, "[lo, hi] arm elevation scale of the gesture pose");
    v("reach", reach, "[lo, hi] share of the way to the pose the arm goes (0.5: halfway)");
    v("speed", speed, "[lo, hi] rise / return speed factor (> 1 brisk)");
    v("lean_deg", lean_deg, "[lo, hi] sideways lean of left / right, deg");
    v("walk_speed", walk_speed, "[lo, hi] follow walk speed, m/s");
    v("arc_radius", arc_radius, "[lo, hi] radius of the follow walk's arc, m");
  }
  void Validate() const;
};

/// Training demonstrators and evaluation participants are disjoint sets (separate RNG streams).
/// `hard`: evaluation participants unlike the demonstrators (wider ranges).
enum class Pool { kTrain = 0, kEval, kHard };

/// The pools' ranges (`scenario.participants`).
struct ParticipantPools {
  ParticipantRanges train;  // the demonstrators (collect)
  ParticipantRanges eval;   // the held-out study participants (study.pool: eval)
  ParticipantRanges hard = Hard();  // study.pool: hard
  /// The hard pool's defaults: past the demonstrators' ranges on every axis (taller and
  /// shorter, other proportions, grey and white shirts, arms raised part of the way, slow and
  /// brisk gestures, little and much lean, slower and faster walks).
  static ParticipantRanges Hard();
  const ParticipantRanges& Of(Pool pool) const;  // the pool's ranges
  template <class V>
  void Visit(V& v) {
    v("train", train, "demonstrators (the collection)");
    v("eval", eval, "held-out study participants (study.pool: eval)");
    v("hard", hard, "people unlike the demonstrators (study.pool: hard)");
  }
};

/// Bystanders (`scenario.bystanders`): people in the room besides the gesturing one, none by
/// default. `count` people are drawn in turn from `kinds` (a pair takes two places):
/// - walker: walks back and forth across the robot's route between two points near the side
///   walls at `walk_speed`, avoiding the robot, the other people and the walls (sim/crowd.h);
/// - standing: stands off the route, idling, facing anywhere;
/// - pair: two people facing each other `pair_distance_m` apart off the route, talking (idle
///   sway, head turns, the odd hand movement);
/// - gesture_away: stands off the route turned away from the robot and makes a gesture
///   (circle, left or right) at someone else, every `gesture_period_s`.
/// Their looks are drawn from `pool`'s participant ranges with ids no study participant has;
/// their places from Rng::Stream(scenario seed + `seed`, "sim.bystanders"), so changing `seed`
/// changes the bystanders and nothing else.
struct BystanderConfig {
  int count = 0;
  std::vector<std::string> kinds = {"walker"};
  uint64_t seed = 0;
  std::array<double, 2> walk_speed = {0.8, 1.5};   // m/s, drawn per walker
  double route_clearance_m = 1.8;    // standing people keep this far from the robot's route
  double person_clearance_m = 1.6;   // ... and from the gesturing person (centre distance)
  double wall_margin_m = 0.6;        // walkers turn this far from the walls
  double pair_distance_m = 1.1;      // m between the two people of a pair
  double gesture_period_s = 7.0;     // gesture_away: a gesture every this many seconds
  std::string pool = "eval";         // whose ranges their looks are drawn from
  template <class V>
  void Visit(V& v) {
    v("count", count, "people besides the gesturing one (0: none)");
    v("kinds", kinds, "drawn in turn: walker, standing, pair (two people), gesture_away");
    v("seed", seed, "added to the scenario seed for the bystanders' draws");
    v("walk_speed", walk_speed, "[lo, hi] walkers' preferred speed, m/s");
    v("route_clearance_m", route_clearance_m, "standing bystanders' distance from the route, m");
    v("person_clearance_m", person_clearance_m, "bystanders' distance from the gesturing person, m");
    v("wall_margin_m", wall_margin_m, "walkers turn this far from the walls, m");
    v("pair_distance_m", pair_distance_m, "distance between the two people of a pair, m");
    v("gesture_period_s", gesture_period_s, "gesture_away: seconds between gestures");
    v("pool", pool, "participant ranges the bystanders' looks come from: train|eval|hard");
  }
  void Validate() const;
};

struct ScenarioConfig {
  std::array<double, 2> person_x = {-0.3, 0.3};         // m, person position around the centre
  std::array<double, 2> person_y = {-0.3, 0.3};
  std::array<double, 2> start_distance = {4.6, 5.2};    // m from the person, along -x
  std::array<double, 2> start_lateral = {-0.4, 0.4};    // m, along y
  std::array<double, 2> goal_distance = {4.6, 5.2};     // m from the person, along +x
  std::array<double, 2> goal_lateral = {-0.4, 0.4};
  double start_heading_jitter_deg = 8.0;                 // robot heading around "toward goal"
  double person_facing_jitter_deg = 8.0;                 // person yaw around "facing the start"
  double distractor_probability = 0.5;                   // gesture none: touch face / cross arms / shift / wave away
  // gesture none: the motions a distractor is drawn from, equally likely (a name twice counts
  // twice: the default draws each of the four with 1/4)
  std::vector<std::string> distractors = {"touch_face", "cross_arms", "shift", "wave_away"};
  double goal_radius = 0.5;                              // m, goal region
  double follow_end_fraction = 0.75;                     // end region along person -> goal
  double follow_end_lateral = 1.2;                       // m, end region offset to the arc's side
  double follow_end_radius = 0.8;                        // m
  ParticipantPools participants;                         // who the people are, per pool
  BystanderConfig bystanders;                            // other people in the room (none)
  template <class V>
  void Visit(V& v) {
    v("person_x", person_x, "[lo, hi] person x, m");
    v("person_y", person_y, "[lo, hi] person y, m");
    v("start_distance", start_distance, "[lo, hi] start distance behind the person (-x), m");
    v("start_lateral", start_lateral, "[lo, hi] start y offset, m");
    v("goal_distance", goal_distance, "[lo, hi] goal distance beyond the person (+x), m");
    v("goal_lateral", goal_lateral, "[lo, hi] goal y offset, m");
    v("start_heading_jitter_deg", start_heading_jitter_deg, "robot start heading jitter, deg");
    v("person_facing_jitter_deg", person_facing_jitter_deg, "person yaw jitter, deg");
    v("distractor_probability", distractor_probability, "gesture none: chance of a distractor");
    v("distractors", distractors,
      "gesture none: the motions drawn from, equally likely (touch_face|cross_arms|shift|wave_away)");
    v("goal_radius", goal_radius, "goal region radius, m");
    v("follow_end_fraction", follow_end_fraction, "follow: end region along person->goal (0..1)");
    v("follow_end_lateral", follow_end_lateral, "follow: end region lateral offset, m");
    v("follow_end_radius", follow_end_radius, "follow: end region radius, m");
    v("participants", participants, "the ranges each pool's participants are drawn from");
    v("bystanders", bystanders, "people in the room besides the gesturing one");
  }
  void Validate() const;
};

}  // namespace g2p::sim
