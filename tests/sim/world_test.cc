#include "g2p/sim/world.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "g2p/core/error.h"
#include "g2p/sim/lidar.h"
#include "g2p_test_support.h"

namespace g2p::sim {
namespace {

constexpr double kPi = std::numbers::pi;
using ::testing::HasSubstr;
using test_support::ErrorOf;

// person at the origin facing the robot, which starts at -x looking at the person
Scenario StraightScenario(Gesture g, double start_x = -4.5, int participant = 3) {
  Scenario sc;
  sc.start = Pose2(start_x, 0, 0);
  sc.goal = {4.5, 0};
  sc.person = Pose2(0, 0, kPi);
  sc.gesture = g;
  sc.participant_id = participant;
  sc.style = DrawParticipant(participant, Pool::kTrain);
  sc.follow_end = {3.0, 1.0};
  return sc;
}

// pixel of a robot-frame point in the head camera (x right, y down from the top-left)
Eigen::Vector2d Project(const SimConfig& c, const Eigen::Vector3d& p_R) {
  const double tau = c.camera.tilt_deg * kPi / 180.0;
  const Eigen::Vector3d q = p_R - Eigen::Vector3d(c.camera.forward, 0, c.camera.height);
  const Eigen::Vector3d d(std::cos(tau), 0, std::sin(tau)), up(-std::sin(tau), 0, std::cos(tau)),
      right(0, -1, 0);
  const double n = c.camera.resolution;
  const double f = 0.5 * n / std::tan(0.5 * c.camera.fovy_deg * kPi / 180.0);
  return {0.5 * n + f * q.dot(right) / q.dot(d), 0.5 * n - f * q.dot(up) / q.dot(d)};
}

TEST(World, ResetGivesObservationShapes) {
  SimConfig cfg;
  World w = World::Create(cfg);
  const Observation& obs = w.Reset(StraightScenario(Gesture::kLeft), 1);
  EXPECT_EQ(obs.step, 0);
  EXPECT_EQ(obs.image_size, 64);
  EXPECT_EQ(obs.rgb.size(), 64u * 64u * 3u);
  EXPECT_EQ(obs.occupancy.width(), 256);
  EXPECT_EQ(obs.occupancy.height(), 256);
  EXPECT_NEAR(obs.occupancy.resolution(), 0.05, 1e-12);
  EXPECT_EQ(obs.goal, Eigen::Vector2d(4.5, 0));
  EXPECT_EQ(w.info().phase, GesturePhase::kNotStarted);
  // the person stands out from the background in the image centre column
  int person_pixels = 0;
  const Eigen::Vector2d c = Project(cfg, {4.5, 0, 1.0});
  for (int y = 0; y < 64; ++y) {
    const uint8_t* px = &obs.rgb[(size_t(y) * 64 + int(c.x())) * 3];
    person_pixels += std::abs(px[0] - px[2]) > 40;  // saturated shirt/pants vs grey room
  }
  EXPECT_GT(person_pixels, 6);
}

TEST(World, GestureStartsAfterTheRobotMovesPlusDelay) {
  World w = World::Create(SimConfig{});
  const Scenario sc = StraightScenario(Gesture::kCircle);
  w.Reset(sc, 2);
  StepInfo info;
  for (int i = 0; i < 10; ++i) w.Step({0.0, 0.0}, &info);
  EXPECT_LT(info.robot_moving_t, 0);
  EXPECT_EQ(info.phase, GesturePhase::kNotStarted);
  w.Step({0.3, 0.0}, &info);
  EXPECT_NEAR(info.robot_moving_t, 1.1, 1e-9);
  EXPECT_NEAR(info.gesture_onset_t, 1.1 + sc.style.onset_delay, 1e-9);
  bool saw_hold = false;
  for (int i = 0; i < 60; ++i) {
    w.Step({0.1, 0.0}, &info);
    saw_hold = saw_hold || info.phase == GesturePhase::kHold;
    if (info.phase == GesturePhase::kHold) {
      EXPECT_GT(info.keypoints_W[kRightHand].z(), info.keypoints_W[kHead].z());
    }
  }
  EXPECT_TRUE(saw_hold);
  EXPECT_EQ(info.phase, GesturePhase::kDone);
}

TEST(World, CameraSeesLeftAndRightOnTheCorrectSideOfThePerson) {
  SimConfig cfg;
  cfg.person.idle_amplitude = 0.0;
  World w = World::Create(cfg);
  auto hold_image = [&](Gesture g) {
    Scenario sc = StraightScenario(g);
    sc.style.onset_delay = 0.0;
    w.Reset(sc, 3);
    StepInfo info;
    const PersonAnimator& p = w.person();
    // creep forward so the gesture starts, then stop in its hold
    w.Step({0.1, 0.0}, &info);
    const double t_hold = info.gesture_onset_t + p.rise_time() + 0.3;
    while (info.t < t_hold) w.Step({0.0, 0.0}, &info);
    if (g != Gesture::kNone) {
      EXPECT_EQ(info.phase, GesturePhase::kHold);
    }
    return std::make_pair(w.observation().rgb, info);
  };
  const auto [idle, info0] = hold_image(Gesture::kNone);
  const auto [left, info_l] = hold_image(Gesture::kLeft);
  const auto [right, info_r] = hold_image(Gesture::kRight);
  // the person faces the robot: their left arm appears on the image's right
  const Eigen::Vector2d pelvis =
      Project(cfg, Eigen::Vector3d(info0.X_WR.InverseTransformPoint({0, 0}).x(), 0, 1.0));
  auto diff_stats = [&](const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
    int n = 0, n_image_right = 0, n_image_left = 0;
    double col = 0, row = 0;
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x) {
        const size_t i = (size_t(y) * 64 + x) * 3;
        const int d = std::abs(a[i] - b[i]) + std::abs(a[i + 1] - b[i + 1]) +
                      std::abs(a[i + 2] - b[i + 2]);
        if (d > 60) {
          ++n, col += x, row += y;
          n_image_right += x > pelvis.x() + 4;
          n_image_left += x < pelvis.x() - 4;
        }
      }
    std::printf("diff: %d px, mean col %.1f row %.1f, right of body %d, left of body %d "
                "(pelvis col %.1f)\n", n, n ? col / n : 0.0, n ? row / n : 0.0, n_image_right,
                n_image_left, pelvis.x());
    return std::make_tuple(n, n_image_right, n_image_left, n ? row / n : 0.0, n ? col / n : 0.0);
  };
  const auto [nl, right_l, left_l, row_l, col_l] = diff_stats(left, idle);
  const auto [nr, right_r, left_r, row_r, col_r] = diff_stats(right, idle);
  const auto [nlr, right_lr, left_lr, row_lr, col_lr] = diff_stats(left, right);
  EXPECT_GT(nl, 8);
  EXPECT_GT(nr, 8);
  EXPECT_GT(nlr, 16);
  // the left arm shows on the image's right of the body, the right arm on its left
  EXPECT_GT(right_l, 2 * left_l + 4);
  EXPECT_GT(left_r, 2 * right_r + 4);
  EXPECT_GT(right_l, right_r + 8);
  EXPECT_GT(left_r, left_l + 8);
  // the changes are in the person's region: around the body, above the knees
  for (double row : {row_l, row_r}) {
    EXPECT_GT(row, 10.0);
    EXPECT_LT(row, pelvis.y());
  }
  for (double col : {col_l, col_r}) EXPECT_LT(std::abs(col - pelvis.x()), 14.0);
}

TEST(World, OccupancyMarksThePersonAtTheTrueDistance) {
  SimConfig cfg;
  cfg.camera.enabled = false;
  cfg.lidar.noise_std = 0.0;
  cfg.lidar.heights = {0.25};  // shins
  cfg.lidar.beams = 1440;
  cfg.person.idle_amplitude = 0.0;
  World w = World::Create(cfg);
  for (double start_x : {-3.0, -1.7}) {
    const Observation& obs = w.Reset(StraightScenario(Gesture::kNone, start_x), 4);
    const StepInfo& info = w.info();
    // expected return on the person's left shin (the robot's right), along the line of sight
    const double z = 0.25;
    const Eigen::Vector3d k = info.keypoints_W[kLeftKnee], a = info.keypoints_W[kLeftFoot];
    const Eigen::Vector3d shin = a + (k - a) * (z - a.z()) / (k.z() - a.z());
    const Eigen::Vector2d shin_R = obs.pose.InverseTransformPoint(shin.head<2>());
    const double r = w.person().dims().r_shin;
    const Eigen::Vector2d hit_R = shin_R - r * shin_R.normalized();
    int cx, cy;
    ASSERT_TRUE(RobotPointToCell(obs.occupancy, hit_R, &cx, &cy));
    int best = 1000;
    for (int dy = -3; dy <= 3; ++dy)
      for (int dx = -3; dx <= 3; ++dx)
        if (obs.occupancy.InBounds(cx + dx, cy + dy) &&
            obs.occupancy.at(cx + dx, cy + dy) == grid::OccupancyGrid::kOccupied)
          best = std::min(best, std::max(std::abs(dx), std::abs(dy)));
    EXPECT_LE(best, 1) << "start_x " << start_x;
    // just in front of the hit (half a metre closer), the beam is free
    const Eigen::Vector2d before = hit_R - 0.5 * hit_R.normalized();
    ASSERT_TRUE(RobotPointToCell(obs.occupancy, before, &cx, &cy));
    EXPECT_EQ(obs.occupancy.at(cx, cy), grid::OccupancyGrid::kFree);
  }
}

TEST(World, OccupancyMarksWallsWhereTheyAre) {
  SimConfig cfg;
  cfg.camera.enabled = false;
  cfg.lidar.noise_std = 0.0;
  World w = World::Create(cfg);
  Scenario sc = StraightScenario(Gesture::kNone);
  sc.person = Pose2(-3.0, -3.5, 0.0);  // out of the way
  sc.start = Pose2(2.0, 0.5, 0.0);
  const Observation& obs = w.Reset(sc, 5);
  auto occupied_near = [&](const Eigen::Vector2d& p_R) {
    int cx, cy;
    if (!RobotPointToCell(obs.occupancy, p_R, &cx, &cy)) return false;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        if (obs.occupancy.InBounds(cx + dx, cy + dy) &&
            obs.occupancy.at(cx + dx, cy + dy) == grid::OccupancyGrid::kOccupied)
          return true;
    return false;
  };
  // east wall face at x = 6 -> 4 m ahead; north wall face at y = 4.5 -> 4 m to the left
  EXPECT_TRUE(occupied_near({4.0, 0.0}));
  EXPECT_TRUE(occupied_near({0.0, 4.0}));
  EXPECT_TRUE(occupied_near({0.0, -5.0}));  // south wall at y = -4.5
  EXPECT_FALSE(occupied_near({3.5, 0.0}));
  int cx, cy;
  ASSERT_TRUE(RobotPointToCell(obs.occupancy, {3.0, 0.0}, &cx, &cy));
  EXPECT_EQ(obs.occupancy.at(cx, cy), grid::OccupancyGrid::kFree);
  ASSERT_TRUE(RobotPointToCell(obs.occupancy, {4.5, 0.0}, &cx, &cy));
  EXPECT_EQ(obs.occupancy.at(cx, cy), grid::OccupancyGrid::kUnknown);  // behind the wall
  // turned by 90 degrees, the north wall is now straight ahead
  sc.start = Pose2(2.0, 0.5, kPi / 2);
  w.Reset(sc, 5);
  EXPECT_TRUE(occupied_near({4.0, 0.0}));
  EXPECT_TRUE(occupied_near({0.0, -4.0}));  // the east wall on the robot's right
}

TEST(World, SameSeedGivesIdenticalEpisodes) {
  SimConfig cfg;
  cfg.robot.noise_v_std = 0.02;
  cfg.robot.noise_w_std = 0.02;
  World w = World::Create(cfg);
  const Scenario sc = MakeScenario(ScenarioConfig{}, cfg.room, Gesture::kFollow, 6, Pool::kEval, 8);
  auto run = [&](uint64_t seed) {
    std::vector<std::vector<uint8_t>> images;
    std::vector<std::vector<int8_t>> grids;
    images.push_back(w.Reset(sc, seed).rgb);
    for (int i = 0; i < 25; ++i) {
      const Observation& o = w.Step({0.5, 0.1});
      images.push_back(o.rgb);
      grids.emplace_back(o.occupancy.data().begin(), o.occupancy.data().end());
    }
    return std::make_pair(images, grids);
  };
  const auto a = run(17);
  const auto b = run(17);
  World other = World::Create(cfg);  // a second world (own renderer context) agrees too
  other.Reset(sc, 17);
  EXPECT_EQ(other.observation().rgb, a.first[0]);
  EXPECT_EQ(a.first, b.first);
  EXPECT_EQ(a.second, b.second);
  const auto c = run(18);
  EXPECT_NE(a.second, c.second);  // the noise streams follow the seed
}

TEST(World, DrivingIntoThePersonIsFlagged) {
  SimConfig cfg;
  cfg.camera.enabled = false;
  World w = World::Create(cfg);
  w.Reset(StraightScenario(Gesture::kNone, -2.0), 1);
  StepInfo info;
  double last = w.info().person_clearance;
  EXPECT_GT(last, 1.0);
  EXPECT_FALSE(w.info().collision);
  bool hit = false;
  for (int i = 0; i < 40 && !hit; ++i) {
    w.Step({0.8, 0.0}, &info);
    if (!info.collision_person) {
      EXPECT_LT(info.person_clearance, last + 1e-9);
      last = info.person_clearance;
    }
    hit = info.collision_person;
  }
  EXPECT_TRUE(hit);
  EXPECT_TRUE(info.collision);
  EXPECT_FALSE(info.collision_static);
  EXPECT_EQ(info.person_clearance, 0.0);
  EXPECT_TRUE(info.ever_collided);
  // the robot base front is within a few cm of the person's body when first flagged
  EXPECT_LT(info.X_WR.x + 0.3, 0.0 + 0.25);
}

// sim.sensors: none by default; odometry is the measured (v, w) and the bumper closes on contact
TEST(World, SensorsAreObservationChannels) {
  SimConfig cfg;
  cfg.camera.enabled = false;
  {
    World plain = World::Create(cfg);
    EXPECT_TRUE(plain.Reset(StraightScenario(Gesture::kNone, -2.0), 1).channels.empty());
  }
  cfg.sensors = {"odometry", "heading", "bumper"};
  World w = World::Create(cfg);
  const Observation& first = w.Reset(StraightScenario(Gesture::kNone, -2.0), 1);
  ASSERT_EQ(first.channels.size(), 3u);
  EXPECT_EQ(first.channels[0].name, "odometry");
  EXPECT_EQ(first.channels[0].mirror, (std::vector<float>{1.f, -1.f}));
  EXPECT_EQ(FindChannel(first.channels, "heading")->values, std::vector<float>{0.f});
  EXPECT_EQ(FindChannel(first.channels, "heading")->mirror, std::vector<float>{-1.f});
  EXPECT_EQ(FindChannel(first.channels, "bumper")->values, std::vector<float>{0.f});
  bool closed = false;
  double turned = 0;  // the measured yaw rate, summed
  for (int i = 0; i < 40 && !closed; ++i) {
    const Observation& o = w.Step({0.8, 0.02});
    const Channel* odo = FindChannel(o.channels, "odometry");
    ASSERT_NE(odo, nullptr);
    EXPECT_FLOAT_EQ(odo->values[0], float(o.velocity.v));
    EXPECT_FLOAT_EQ(odo->values[1], float(o.velocity.w));
    turned += o.velocity.w * cfg.dt();
    EXPECT_NEAR(FindChannel(o.channels, "heading")->values[0], turned, 1e-5) << "step " << i;
    closed = FindChannel(o.channels, "bumper")->values[0] == 1.f;
    EXPECT_EQ(closed, w.info().collision) << "step " << i;
  }
  EXPECT_TRUE(closed) << "the bumper closes when the base touches the person";
  // the heading does not wrap: spinning in place for more than a turn reads more than 2 pi
  cfg.sensors = {"heading"};
  World spin = World::Create(cfg);
  spin.Reset(StraightScenario(Gesture::kNone, -2.0), 1);
  double heading = 0;
  for (int i = 0; i < 120; ++i)
    heading = FindChannel(spin.Step({0.0, 1.0}).channels, "heading")->values[0];
  EXPECT_GT(heading, 2 * kPi) << "one CCW turn and more";
  EXPECT_EQ(FindChannel(spin.Reset(StraightScenario(Gesture::kNone, -2.0), 1).channels, "heading")
                ->values[0],
            0.f)
      << "a new episode starts from 0";
  cfg.sensors = {"odometry", "sonar"};
  EXPECT_THAT(ErrorOf([&] { World::Create(cfg); }),
              HasSubstr("sim.sensors: unknown sensor 'sonar' (known: odometry, heading, bumper)"));
  cfg.sensors = {"bumper", "bumper"};
  EXPECT_THAT(ErrorOf([&] { World::Create(cfg); }), HasSubstr("'bumper' is listed twice"));
}

// sim.camera.faults: frames dropped (stamp and image stay), frozen (image stays, stamp fresh) or
// black; none by default, where every frame is fresh
TEST(World, CameraFaultsDropFreezeOrBlackenFrames) {
  auto run = [](const std::string& kind, int* faulty) {
    SimConfig cfg;
    cfg.occupancy.size = 64;
    if (!kind.empty()) {
      cfg.camera.faults.rate_hz = 2.0;
      cfg.camera.faults.duration_s = {0.2, 0.4};
      cfg.camera.faults.kinds = {kind};
    }
    World w = World::Create(cfg);
    std::vector<uint8_t> previous = w.Reset(StraightScenario(Gesture::kNone), 3).rgb;
    *faulty = 0;
    for (int i = 0; i < 60; ++i) {
      const Observation& o = w.Step({0.6, 0.0});
      const bool same = o.rgb == previous, black = std::all_of(o.rgb.begin(), o.rgb.end(),
                                                               [](uint8_t b) { return b == 0; });
      const bool stale = o.frame_t < o.t - 1e-9;
      if (kind.empty()) {
        EXPECT_FALSE(same || black || stale) << "step " << i;
      } else if (kind == "drop") {
        EXPECT_EQ(stale, same) << "a dropped frame keeps the old image and stamp, step " << i;
      } else if (kind == "freeze") {
        EXPECT_FALSE(stale);
      } else {
        EXPECT_FALSE(stale || (same && !black));
      }
      *faulty += kind == "black" ? black : same;
      previous = o.rgb;
    }
  };
  int faulty = 0;
  run("", &faulty);
  EXPECT_EQ(faulty, 0);
  for (const char* kind : {"drop", "freeze", "black"}) {
    run(kind, &faulty);
    EXPECT_GT(faulty, 3) << kind;  // 2 bursts/s of 0.2-0.4 s over 6 s: about half the steps
    EXPECT_LT(faulty, 55) << kind;
  }
  SimConfig bad;
  bad.camera.faults.kinds = {"smudge"};
  EXPECT_THAT(ErrorOf([&] { World::Create(bad); }), HasSubstr("unknown kind 'smudge'"));
}

// sim.lidar.dropout: missing beams are invalid readings, counted in lidar_valid, left unknown
TEST(World, MissingLidarBeamsAreCountedAndUnknown) {
  SimConfig cfg;
  cfg.camera.enabled = false;
  World clean = World::Create(cfg);
  cfg.lidar.dropout = 1.0;
  World dead = World::Create(cfg);
  const Observation& a = clean.Reset(StraightScenario(Gesture::kNone), 1);
  EXPECT_DOUBLE_EQ(a.lidar_valid, 1.0);
  EXPECT_GT(a.occupancy.Count().free, 1000);
  const Observation& b = dead.Reset(StraightScenario(Gesture::kNone), 1);
  EXPECT_DOUBLE_EQ(b.lidar_valid, 0.0);
  EXPECT_EQ(b.occupancy.Count().free + b.occupancy.Count().occupied, 0)
      << "no beam, no knowledge: every cell unknown";
}

TEST(World, DrivingIntoAWallIsFlagged) {
  SimConfig cfg;
  cfg.camera.enabled = false;
  cfg.lidar.enabled = false;
  World w = World::Create(cfg);
  Scenario sc = StraightScenario(Gesture::kNone);
  sc.start = Pose2(4.0, 0.0, 0.0);
  w.Reset(sc, 1);
  StepInfo info;
  EXPECT_NEAR(w.info().static_clearance, 6.0 - 4.3, 1e-9);
  EXPECT_EQ(w.layout().obstacles[w.info().nearest_obstacle].name, "wall_east");
  int steps = 0;
  while (!info.collision_static && steps < 60) w.Step({1.0, 0.0}, &info), ++steps;
  EXPECT_TRUE(info.collision_static);
  EXPECT_EQ(w.layout().obstacles[info.nearest_obstacle].name, "wall_east");
  EXPECT_GE(info.X_WR.x + 0.3, 6.0);
  EXPECT_LT(info.X_WR.x + 0.3, 6.0 + 0.11);
}

TEST(World, RobotRespectsLimitsAndTreatsNanAsStop) {
  SimConfig cfg;
  cfg.camera.enabled = false;
  cfg.lidar.enabled = false;
  World w = World::Create(cfg);
  w.Reset(StraightScenario(Gesture::kNone), 1);
  StepInfo info;
  w.Step({5.0, 9.0}, &info);
  EXPECT_NEAR(info.robot_velocity.v, cfg.robot.a_max * cfg.dt(), 1e-12);
  EXPECT_NEAR(info.robot_velocity.w, cfg.robot.alpha_max * cfg.dt(), 1e-12);
  for (int i = 0; i < 30; ++i) w.Step({5.0, 9.0}, &info);
  EXPECT_NEAR(info.robot_velocity.v, cfg.robot.v_max, 1e-12);
  EXPECT_NEAR(info.robot_velocity.w, cfg.robot.w_max, 1e-12);
  for (int i = 0; i < 30; ++i) w.Step({std::nan(""), 0.0}, &info);
  EXPECT_EQ(info.robot_velocity.v, 0.0);
  EXPECT_EQ(info.robot_velocity.w, 0.0);
  EXPECT_TRUE(info.X_WR.IsFinite());
}

TEST(World, BadConfigAndScenarioThrowClearly) {
  SimConfig bad;
  bad.room.width = -1;
  try {
    World::Create(bad);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("width"));
  }
  bad = SimConfig{};
  bad.camera.resolution = 4;
  EXPECT_THROW(World::Create(bad), Error);
  SimConfig cfg;
  cfg.camera.enabled = false;
  World w = World::Create(cfg);
  EXPECT_THROW(w.Step({0.1, 0}), Error);  // before Reset
  Scenario sc = StraightScenario(Gesture::kLeft);
  sc.goal = {6.05, 0.0};
  try {
    w.Reset(sc, 1);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("scenario.goal"));
    EXPECT_THAT(e.what(), HasSubstr("wall_east"));
  }
}

TEST(World, RoomChangesRebuildTheModel) {
  SimConfig cfg;
  cfg.camera.enabled = false;
  cfg.lidar.noise_std = 0.0;
  cfg.lidar.beams = 1440;
  World w = World::Create(cfg);
  Scenario sc = StraightScenario(Gesture::kNone);
  sc.room.pillars.push_back({-2.0, 1.0, 0.3, 2.5});
  const Observation& obs = w.Reset(sc, 1);
  EXPECT_THAT(w.scene_xml(), HasSubstr("pillar_0"));
  EXPECT_EQ(w.layout().obstacles.size(), 5u);
  // the pillar's near face on the line of sight from the robot at (-4.5, 0)
  const Eigen::Vector2d to_c = Eigen::Vector2d(-2.0, 1.0) - Eigen::Vector2d(-4.5, 0.0);
  const Eigen::Vector2d face = to_c - 0.3 * to_c.normalized();
  int cx, cy, found = 0;
  ASSERT_TRUE(RobotPointToCell(obs.occupancy, face, &cx, &cy));
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      found += obs.occupancy.at(cx + dx, cy + dy) == grid::OccupancyGrid::kOccupied;
  EXPECT_GT(found, 0);
  // back to the plain room: the pillar is gone
  w.Reset(StraightScenario(Gesture::kNone), 1);
  EXPECT_EQ(w.layout().obstacles.size(), 4u);
  EXPECT_EQ(w.observation().occupancy.at(cx, cy), grid::OccupancyGrid::kFree);
}

TEST(Mujoco, ErrorsThrowInsteadOfWaitingForEnter) {
  InstallMujocoHandlers();
  try {
    mju_error("test failure 42");
    FAIL() << "mju_error returned";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("MuJoCo error: test failure 42"));
  }
  mju_warning("a warning only logs");  // must return
  SUCCEED();
}

}  // namespace
}  // namespace g2p::sim

namespace g2p::sim {
namespace {

TEST(World, TheBvhClipPlaysInNoneScenariosOnly) {
  SimConfig cfg;
  cfg.camera.enabled = false;
  cfg.person.bvh = std::string(G2P_SOURCE_DIR) + "/tests/sim/data/raise_arm.bvh";
  cfg.person.bvh_loop = false;
  World w = World::Create(cfg);
  // none: the clip's frame 2 (t = 0.2 s) holds the right arm straight up
  w.Reset(StraightScenario(Gesture::kNone), 1);
  w.Step({0, 0});
  w.Step({0, 0});
  const StepInfo& up = w.info();
  EXPECT_NEAR(up.t, 0.2, 1e-9);
  EXPECT_GT(up.keypoints_W[kRightHand].z(), up.keypoints_W[kHead].z() + 0.2);
  EXPECT_LT(up.keypoints_W[kLeftHand].z(), up.keypoints_W[kLeftShoulder].z() + 0.05);  // T-pose
  // a gesture scenario ignores the clip: the scripted idle pose, both hands low
  w.Reset(StraightScenario(Gesture::kLeft), 1);
  w.Step({0, 0});
  w.Step({0, 0});
  EXPECT_LT(w.info().keypoints_W[kRightHand].z(), w.info().keypoints_W[kRightShoulder].z());
  // a clip that does not parse is an error naming the file
  SimConfig bad = cfg;
  bad.person.bvh = std::string(G2P_SOURCE_DIR) + "/tests/sim/data/make_bvh.py";
  try {
    World::Create(bad);
    FAIL() << "a Python file played as a clip";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("make_bvh.py:1: expected 'HIERARCHY'"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace g2p::sim
