#include "g2p/sim/figures.h"
#include "g2p/sim/bvh.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "g2p/core/config.h"
#include "g2p/core/error.h"
#include "g2p/core/fileio.h"
#include "g2p/core/log.h"
#include "g2p/sim/lidar.h"

namespace g2p::sim {

namespace {

struct DemoConfigFile {
  SimConfig sim;
  ScenarioConfig scenario;
  template <class V>
  void Visit(V& v) {
    v("sim", sim);
    v("scenario", scenario);
  }
};

std::vector<Eigen::Vector2d> BoxCorners(const Eigen::Vector2d& c, double hx, double hy,
                                        double yaw) {
  const Pose2 X(c, yaw);
  return {X * Eigen::Vector2d(hx, hy), X * Eigen::Vector2d(-hx, hy), X * Eigen::Vector2d(-hx, -hy),
          X * Eigen::Vector2d(hx, -hy)};
}

}  // namespace

Image CameraImage(const Observation& obs) {
  Image img;
  if (obs.image_size <= 0) return img;
  img.width = img.height = obs.image_size;
  img.channels = 3;
  img.pixels = obs.rgb;
  return img;
}

void DrawRoom(Canvas* c, const SceneLayout& L) {
  c->WorldPolygon({{L.x_min, L.y_min}, {L.x_max, L.y_min}, {L.x_max, L.y_max}, {L.x_min, L.y_max}},
                  Color::Rgb(236, 233, 226));
  for (double x = std::ceil(L.x_min); x <= L.x_max; x += 1.0)
    c->WorldPolyline({{x, L.y_min}, {x, L.y_max}}, Color::Rgb(215, 212, 205), 0.6);
  for (double y = std::ceil(L.y_min); y <= L.y_max; y += 1.0)
    c->WorldPolyline({{L.x_min, y}, {L.x_max, y}}, Color::Rgb(215, 212, 205), 0.6);
  for (const StaticObstacle& o : L.obstacles) {
    if (o.kind == StaticObstacle::Kind::kCircle)
      c->WorldCircle(o.centre, o.radius, Color::Rgb(90, 90, 90));
    else
      c->WorldPolygon(BoxCorners(o.centre, o.half_x, o.half_y, o.yaw), Color::Rgb(90, 90, 90));
  }
}

void DrawTopDown(const SceneLayout& L, const Scenario& sc, const RobotConfig& robot,
                 const std::vector<Pose2>& robot_track, const std::vector<Pose2>& person_track,
                 const std::array<Footprint, kNumSegments>* fp, const std::string& path,
                 const std::vector<std::vector<Pose2>>& bystander_tracks) {
  Canvas c(960, 760);
  c.Clear(Color::Rgb(255, 255, 255));
  c.SetView(L.x_min - 0.5, L.y_min - 0.5, L.x_max + 0.5, L.y_max + 0.5, 30);
  DrawRoom(&c, L);
  // goal region, follow end region, start
  c.WorldCircle(sc.goal, sc.goal_radius, Color::Rgb(60, 110, 230, 0.35));
  c.WorldCircleOutline(sc.goal, sc.goal_radius, Color::Rgb(40, 80, 200), 1.5);
  if (sc.gesture == Gesture::kFollow) {
    std::vector<Eigen::Vector2d> ring;
    for (int i = 0; i <= 48; ++i) {
      const double a = 2 * M_PI * i / 48;
      ring.push_back(sc.follow_end + sc.follow_end_radius * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
    c.WorldPolyline(ring, Color::Rgb(20, 20, 20), 1.2, true);
  }
  c.WorldCircle(sc.start.translation(), 0.25, Color::Rgb(220, 40, 40, 0.6));
  // person track and body
  if (person_track.size() > 1) {
    std::vector<Eigen::Vector2d> pts;
    for (const Pose2& p : person_track) pts.push_back(p.translation());
    c.WorldPolyline(pts, Color::Rgb(20, 20, 20), 1.5, true);
  }
  if (fp) {
    for (const Footprint& f : *fp) {
      const Eigen::Vector2d a = c.ToPixel(f.a), b = c.ToPixel(f.b);
      const double w = 2 * c.ToPixelLength(f.radius);
      c.Line(a.x(), a.y(), b.x(), b.y(), Color::Rgb(30, 30, 30), w);
      c.Circle(a.x(), a.y(), w / 2, Color::Rgb(30, 30, 30));
      c.Circle(b.x(), b.y(), w / 2, Color::Rgb(30, 30, 30));
    }
  }
  if (!person_track.empty()) {
    const Pose2& p = person_track.back();
    c.WorldArrow(p.translation(), p * Eigen::Vector2d(0.6, 0), Color::Rgb(200, 120, 0), 2.0);
  }
  // bystanders: their tracks in teal, a body disc and facing arrow where they ended, a label
  for (size_t i = 0; i < bystander_tracks.size() && i < sc.bystanders.size(); ++i) {
    const std::vector<Pose2>& tr = bystander_tracks[i];
    if (tr.empty()) continue;
    if (tr.size() > 1) {
      std::vector<Eigen::Vector2d> pts;
      for (const Pose2& p : tr) pts.push_back(p.translation());
      c.WorldPolyline(pts, Color::Rgb(0, 140, 140, 0.8), 1.5);
    }
    const Pose2& p = tr.back();
    c.WorldCircle(p.translation(), 0.25, Color::Rgb(0, 120, 120, 0.85));
    c.WorldArrow(p.translation(), p * Eigen::Vector2d(0.5, 0), Color::Rgb(0, 90, 90), 2.0);
    const Eigen::Vector2d px = c.ToPixel(p.translation() + Eigen::Vector2d(0.3, 0.3));
    const Bystander& b = sc.bystanders[i];
    c.Text(px.x(), px.y(),
           fmt::format("{}{}", BystanderKindName(b.kind),
                       b.kind == BystanderKind::kGestureAway
                           ? fmt::format(" ({})", GestureName(b.gesture))
                           : std::string()),
           12, Color::Rgb(0, 90, 90));
  }
  // robot track and final footprint
  if (robot_track.size() > 1) {
    std::vector<Eigen::Vector2d> pts;
    for (const Pose2& p : robot_track) pts.push_back(p.translation());
    c.WorldPolyline(pts, Color::Rgb(200, 30, 140), 2.0);
  }
  if (!robot_track.empty()) {
    const Pose2& r = robot_track.back();
    c.WorldPolygon(BoxCorners(robot.base_centre(r), robot.length / 2, robot.width / 2, r.theta),
                   Color::Rgb(50, 55, 65, 0.8));
    c.WorldArrow(r.translation(), r * Eigen::Vector2d(0.5, 0), Color::Rgb(240, 160, 20), 2.0);
  }
  c.Text(12, 22,
         fmt::format("gesture {}{}  participant {} ({})", GestureName(sc.gesture),
                     sc.distractor != Distractor::kNone
                         ? fmt::format(" + {}", DistractorName(sc.distractor))
                         : std::string(),
                     sc.participant_id, PoolName(sc.pool)),
         16, Color::Rgb(0, 0, 0), true);
  c.SavePng(path);
}

namespace {

// what the demo drive recorded: the camera frames and their times, both tracks
struct DemoRecording {
  std::vector<Image> frames;
  std::vector<double> times;
  std::vector<Pose2> robot_track, person_track;
  std::vector<Image> grids;                        // the occupancy grid of each frame
  std::vector<std::vector<Pose2>> bystander_tracks;  // one per bystander
};

// RGB copy of a grey or RGB image
Image AsRgb(const Image& im) {
  if (im.channels == 3) return im;
  Image out(im.width, im.height, 3);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      for (int ch = 0; ch < 3; ++ch) out.at(x, y)[ch] = im.at(x, y)[0];
  return out;
}

// the drive as the robot sensed it: 8 moments with bystanders in the camera's view (spread over
// those moments; over the whole drive when there are fewer), the frame above its occupancy grid
Image DriveSheet(const DemoRecording& rec, double fov_deg, int upscale) {
  const size_t n = std::min({rec.frames.size(), rec.grids.size(), rec.robot_track.size()});
  std::vector<size_t> seen;  // the steps where someone besides the person is in view
  for (size_t k = 0; k < n; ++k) {
    const Pose2& X_WR = rec.robot_track[k];
    bool any = false;
    for (const auto& track : rec.bystander_tracks) {
      if (k >= track.size()) continue;
      const Eigen::Vector2d p = X_WR.InverseTransformPoint(track[k].translation());
      any = any || (p.x() > 0.5 && p.norm() < 8.0 &&
                    std::abs(std::atan2(p.y(), p.x())) < 0.5 * fov_deg * M_PI / 180.0);
    }
    if (any) seen.push_back(k);
  }
  if (seen.size() < 8) {
    seen.clear();
    for (size_t k = 0; k < n; ++k) seen.push_back(k);
  }
  std::vector<Image> cams, grids;
  for (int i = 0; i < 8 && !seen.empty(); ++i) {
    const size_t k = seen[std::min(seen.size() - 1, size_t(double(i) * double(seen.size() - 1) / 7.0 + 0.5))];
    const Image cam = Upscale(rec.frames[k], upscale);
    const Image grid = AsRgb(rec.grids[k]);
    cams.push_back(cam);
    grids.push_back(Upscale(grid, std::max(1, cam.width / std::max(1, grid.width))));
  }
  std::vector<Image> all = cams;
  all.insert(all.end(), grids.begin(), grids.end());
  return ContactSheet(all, int(cams.size()), 4);
}

// drives the robot toward a via point beside the person on its right, then to the goal,
// writing each step's camera frame and occupancy grid; sets the steps, collided and
// reached_goal of `result` (frames_dir set)
void DriveDemo(World& world, const Scenario& sc, const DemoOptions& o, Observation* obs_io,
               StepInfo* info, DemoRecording* rec, DemoResult* result) {
  Observation& obs = *obs_io;
  rec->robot_track = {obs.pose};
  rec->person_track = {info->X_WH};
  rec->bystander_tracks.assign(size_t(info->num_bystanders), {});
  auto track_bystanders = [&] {
    for (int i = 0; i < info->num_bystanders; ++i)
      rec->bystander_tracks[size_t(i)].push_back(info->bystanders[size_t(i)].X_WH);
  };
  track_bystanders();
  const Eigen::Vector2d to_goal = (sc.goal - sc.start.translation()).normalized();
  const Eigen::Vector2d right(to_goal.y(), -to_goal.x());
  const Eigen::Vector2d via = sc.person.translation() + o.pass_offset * right;
  bool via_done = false;
  const int max_steps = o.steps > 0 ? o.steps : 400;
  auto save = [&](int k) {
    if (obs.image_size > 0) {
      rec->frames.push_back(CameraImage(obs));
      rec->times.push_back(obs.t);
      WritePng(fmt::format("{}/cam_{:04d}.png", result->frames_dir, k), rec->frames.back());
    }
    rec->grids.push_back(OccupancyImage(obs.occupancy));
    WritePng(fmt::format("{}/occ_{:04d}.png", result->frames_dir, k), rec->grids.back());
  };
  save(0);
  int k = 0;
  for (k = 1; k <= max_steps; ++k) {
    const Eigen::Vector2d target = via_done ? sc.goal : via;
    const Eigen::Vector2d d = target - obs.pose.translation();
    if (!via_done && (d.norm() < 0.8 || d.dot(to_goal) < 0)) via_done = true;
    const double heading_error = WrapAngle(std::atan2(d.y(), d.x()) - obs.pose.theta);
    obs = world.Step({o.speed, std::clamp(1.5 * heading_error, -0.8, 0.8)}, info);
    rec->robot_track.push_back(obs.pose);
    rec->person_track.push_back(info->X_WH);
    track_bystanders();
    result->collided = result->collided || info->collision;
    save(k);
    if (o.steps == 0 && info->at_goal) {
      result->reached_goal = true;
      break;
    }
  }
  result->steps = std::min(k, max_steps);
}

// contact sheet: 16 frames of the gesture as the robot sees it, from just before onset to
// after the return
Image GestureSheet(const PersonAnimator& p, const Scenario& sc, const DemoRecording& rec,
                   int upscale) {
  double t0 = 0, t1 = rec.times.back();
  if (const BvhMotion* clip = p.clip()) {
    t1 = std::min(t1, clip->duration());  // the clip, start to end
  } else if (p.onset() >= 0) {
    t0 = std::max(0.0, p.onset() - 0.4);
    t1 = p.onset() + p.rise_time() + p.hold_time() + p.return_time() + 0.4;
    if (sc.gesture == Gesture::kFollow) t1 += p.turn_time() + 2.5;
  }
  std::vector<Image> pick;
  const int n = 16;
  for (int i = 0; i < n; ++i) {
    const double t = t0 + (t1 - t0) * i / (n - 1);
    size_t best = 0;
    for (size_t j = 0; j < rec.times.size(); ++j)
      if (std::abs(rec.times[j] - t) < std::abs(rec.times[best] - t)) best = j;
    pick.push_back(Upscale(rec.frames[best], upscale));
  }
  return ContactSheet(pick, 8, 4);
}

// the person's body footprint at the moment of the gesture's hold (following: at time t_end)
std::array<Footprint, kNumSegments> HoldFootprint(const PersonAnimator& p, const Scenario& sc,
                                                  double t_end) {
  std::array<Footprint, kNumSegments> fp;
  SkeletonState sk;
  PersonPose pose;
  const double th = p.onset() >= 0 ? p.onset() + p.rise_time() + 0.5 * p.hold_time() : 0.0;
  p.Evaluate(sc.gesture == Gesture::kFollow ? t_end : th, &pose, nullptr);
  ForwardKinematics(p.dims(), pose, &sk);
  PersonFootprint(p.dims(), sk, &fp);
  return fp;
}

}  // namespace

Image PoolSheet(const SimConfig& sim_config, const ScenarioConfig& scenario_config,
                Gesture gesture, Pool pool, int count, uint64_t seed, int upscale) {
  Require(count >= 1 && count <= 256, "pool sheet: count must be in [1, 256], got {}", count);
  Require(sim_config.camera.enabled, "pool sheet: the camera is off (sim.camera.enabled)");
  World world = World::Create(sim_config);
  std::vector<Image> tiles;
  for (int id = 0; id < count; ++id) {
    const Scenario sc = MakeScenario(scenario_config, sim_config.room, gesture, id, pool, seed);
    Observation obs = world.Reset(sc, seed);
    for (int step = 0; step < 400; ++step) {
      const PersonAnimator& p = world.person();
      if (p.onset() >= 0 && obs.t >= p.onset() + p.rise_time() + 0.5 * p.hold_time()) break;
      obs = world.Step({0.3, 0.0});
    }
    tiles.push_back(Upscale(CameraImage(obs), upscale));
  }
  return ContactSheet(tiles, std::min(count, 8), 4);
}

DemoResult RunSimDemo(const SimConfig& sim_config, const ScenarioConfig& scenario_config,
                      const DemoOptions& o) {
  Require(!o.out_dir.empty(), "sim demo: --out DIR is required");
  Require(o.steps >= 0, "sim demo: --steps must be >= 0, got {}", o.steps);
  Require(o.speed > 0, "sim demo: --speed must be > 0, got {}", o.speed);
  Require(o.upscale >= 1 && o.upscale <= 16, "sim demo: upscale must be in [1, 16]");
  MakeDirs(o.out_dir + "/frames");
  WriteConfig(DemoConfigFile{sim_config, scenario_config}, o.out_dir + "/sim.yaml");

  World world = World::Create(sim_config);
  const Scenario sc = MakeScenario(scenario_config, sim_config.room, o.gesture, o.participant,
                                   o.pool, o.seed);
  Observation obs = world.Reset(sc, o.seed);
  WriteFileAtomic(o.out_dir + "/scene.xml", world.scene_xml());
  StepInfo info = world.info();
  DemoResult result;
  result.frames_dir = o.out_dir + "/frames";
  DemoRecording rec;
  DriveDemo(world, sc, o, &obs, &info, &rec, &result);
  if (!rec.frames.empty()) {
    result.contact_sheet = o.out_dir + "/gesture_sheet.png";
    WritePng(result.contact_sheet, GestureSheet(world.person(), sc, rec, o.upscale));
  }
  result.top_down = o.out_dir + "/top_down.png";
  const std::array<Footprint, kNumSegments> fp = HoldFootprint(world.person(), sc, obs.t);
  DrawTopDown(world.layout(), sc, sim_config.robot, rec.robot_track, rec.person_track, &fp,
              result.top_down, rec.bystander_tracks);
  if (!sc.bystanders.empty() && !rec.frames.empty()) {
    result.drive_sheet = o.out_dir + "/drive_sheet.png";
    WritePng(result.drive_sheet, DriveSheet(rec, sim_config.camera.fovy_deg, o.upscale));
  }
  log::info("sim: {} steps, frames in {}, contact sheet {}, top-down {}", result.steps,
            result.frames_dir, result.contact_sheet, result.top_down);
  return result;
}

}  // namespace g2p::sim
