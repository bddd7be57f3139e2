#include "g2p/sim/world.h"
#include "g2p/sim/bvh.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <limits>
#include <mutex>
#include <numbers>
#include <span>
#include <string_view>

#include "egl_context.h"
#include "g2p/core/error.h"
#include "g2p/core/log.h"
#include "g2p/core/rng.h"
#include "g2p/sim/crowd.h"
#include "g2p/sim/lidar.h"
#include "geometry.h"

namespace g2p::sim {

namespace {

constexpr double kPi = std::numbers::pi;

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

void MujocoError(const char* msg) { throw Error(fmt::format("MuJoCo error: {}", msg)); }
void MujocoWarning(const char* msg) { log::warn("MuJoCo warning: {}", msg); }

void ValidateConfig(const SimConfig& c) {
  c.room.Validate();
  c.robot.Validate();
  c.camera.Validate();
  c.lidar.Validate();
  c.occupancy.Validate();
  c.render.Validate();
  c.person.Validate();
}

struct PersonGeom {
  int id;
  int seg;
  int k;
};

// a bystander's model ids and per-step state
struct BystanderBody {
  std::array<int, kNumSegments> seg_mocap{};
  std::vector<PersonGeom> geoms;
  PersonAnimator anim;
  PersonPose pose;
  SkeletonState skeleton;
  std::array<Footprint, kNumSegments> footprint;
  Pose2 prev_root;
  int walker = -1;  // index into World::Impl::walkers, -1 for a standing person
};

}  // namespace

void InstallMujocoHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = MujocoError;
    mju_user_warning = MujocoWarning;
  });
}

struct World::Impl {
  SimConfig cfg;
  RoomConfig room;
  SceneLayout layout;
  std::string xml;
  mjModel* m = nullptr;
  mjData* d = nullptr;
  // renderer
  std::unique_ptr<EglContext> egl;
  bool render_ready = false;
  mjvScene scn;
  mjvCamera cam;
  mjvOption opt;
  mjrContext con;
  // ids
  int robot_mocap = -1;
  std::array<int, kNumSegments> seg_mocap{};
  std::vector<PersonGeom> person_geoms;
  int model_bystanders = 0;  // bystander bodies in the model
  std::vector<BystanderBody> others;
  std::vector<Walker> walkers;
  std::vector<CrowdAgent> crowd;  // who the walkers avoid this step
  mjtByte lidar_groups[mjNGROUP] = {0};
  // episode
  Scenario scenario;
  PersonAnimator person;
  std::shared_ptr<const BvhMotion> clip;  // sim.person.bvh, retargeted once
  std::shared_ptr<const BvhMotion> bystander_clip;  // sim.person.bystander_bvh
  Rng rng_lidar{0}, rng_act{0}, rng_camera_faults{0};
  // the injected camera fault now (sim.camera.faults): its kind ("" none) and end time
  std::string camera_fault;
  double camera_fault_until = 0.0;
  Pose2 X_WR;
  Twist vel_state, vel_achieved;
  double heading = 0.0;  // the integrated yaw rate since Reset (the "heading" sensor), rad
  int64_t step = 0;
  double t = 0.0;
  double t_moving = -1.0;
  Pose2 X_WH_prev;
  bool ever_collided = false;
  bool has_episode = false;
  // workspace
  PersonPose pose;
  SkeletonState skeleton;
  std::array<Footprint, kNumSegments> footprint;
  std::vector<double> ranges;
  std::vector<uint8_t> pixels;
  Observation obs;
  StepInfo info;
  StepTimings timings;

  ~Impl() { FreeModel(); }

  void FreeModel() {
    if (render_ready) {
      egl->MakeCurrent();
      mjr_freeContext(&con);
      mjv_freeScene(&scn);
      render_ready = false;
    }
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
    d = nullptr;
    m = nullptr;
  }

  // the mocap ids and geoms of person `who` (0 the gesturing one, i >= 1 bystander i - 1)
  void LookupPerson(int who, std::array<int, kNumSegments>* mocap,
                    std::vector<PersonGeom>* geoms) {
    const PersonNames names = PersonNamesOf(who);
    geoms->clear();
    for (int s = 0; s < kNumSegments; ++s) {
      const std::string bname = names.body_prefix + std::string(SegmentName(s));
      const int b = mj_name2id(m, mjOBJ_BODY, bname.c_str());
      (*mocap)[s] = m->body_mocapid[b];
      for (int k = 0; k < 4; ++k) {
        const std::string gname = fmt::format("{}{}_{}", names.geom_prefix, SegmentName(s), k);
        const int g = mj_name2id(m, mjOBJ_GEOM, gname.c_str());
        if (g >= 0) geoms->push_back({g, s, k});
      }
    }
  }

  void BuildModel(const RoomConfig& r, int bystanders = 0) {
    SceneLayout new_layout = MakeLayout(r);
    std::string new_xml = BuildSceneXml(cfg, r, new_layout, bystanders);
    // compile from memory through a one-file VFS
    auto vfs = std::make_unique<mjVFS>();
    mj_defaultVFS(vfs.get());
    const char* name = "g2p_scene.xml";
    if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(new_xml.size())) != 0)
      Fail("MuJoCo VFS: cannot create the scene file");
    const int fi = mj_findFileVFS(vfs.get(), name);
    std::memcpy(vfs->filedata[fi], new_xml.data(), new_xml.size());
    char err[1024] = {0};
    mjModel* new_m = mj_loadXML(name, vfs.get(), err, sizeof(err));
    mj_deleteVFS(vfs.get());
    if (!new_m) Fail("MuJoCo could not compile the generated scene: {}", err);
    FreeModel();
    m = new_m;
    d = mj_makeData(m);
    if (!d) Fail("MuJoCo could not allocate mjData");
    layout = std::move(new_layout);
    xml = std::move(new_xml);
    room = r;
    // ids of the mocap bodies and person geoms
    const int robot_body = mj_name2id(m, mjOBJ_BODY, "robot");
    robot_mocap = m->body_mocapid[robot_body];
    LookupPerson(0, &seg_mocap, &person_geoms);
    model_bystanders = bystanders;
    others.assign(size_t(bystanders), BystanderBody{});
    for (int i = 0; i < bystanders; ++i)
      LookupPerson(i + 1, &others[size_t(i)].seg_mocap, &others[size_t(i)].geoms);
    lidar_groups[kGroupStatic] = 1;
    lidar_groups[kGroupPerson] = 1;
    if (cfg.camera.enabled) MakeRenderer();
  }

  void MakeRenderer() {
    if (!egl) egl = EglContext::Create();
    egl->MakeCurrent();
    mjv_defaultOption(&opt);
    for (int g = 0; g < mjNGROUP; ++g) opt.geomgroup[g] = 0;
    opt.geomgroup[kGroupStatic] = opt.geomgroup[kGroupPerson] = opt.geomgroup[kGroupRobot] =
        opt.geomgroup[kGroupFloor] = 1;
    mjv_defaultCamera(&cam);
    cam.type = mjCAMERA_FIXED;
    cam.fixedcamid = mj_name2id(m, mjOBJ_CAMERA, "head_camera");
    mjv_defaultScene(&scn);
    mjv_makeScene(m, &scn, 1000 + m->ngeom);
    // only what the image needs: no shadows, reflections or horizon haze
    scn.flags[mjRND_SHADOW] = cfg.render.shadows;
    scn.flags[mjRND_REFLECTION] = 0;
    scn.flags[mjRND_HAZE] = 0;
    scn.flags[mjRND_SKYBOX] = cfg.render.skybox;
    scn.flags[mjRND_CULL_FACE] = 1;
    mjr_defaultContext(&con);
    mjr_makeContext(m, &con, mjFONTSCALE_100);
    mjr_setBuffer(mjFB_OFFSCREEN, &con);
    if (con.currentBuffer != mjFB_OFFSCREEN)
      Fail("MuJoCo offscreen framebuffer is not available (EGL/OpenGL setup)");
    if (con.offWidth < cfg.camera.resolution || con.offHeight < cfg.camera.resolution)
      Fail("MuJoCo offscreen buffer {}x{} is smaller than camera.resolution {}", con.offWidth,
           con.offHeight, cfg.camera.resolution);
    render_ready = true;
    const size_t n = size_t(cfg.camera.resolution) * cfg.camera.resolution * 3;
    pixels.assign(n, 0);
  }

  // the style decides a person's geom sizes, offsets and colours
  void ApplyStyle(const std::vector<PersonGeom>& geoms, const ParticipantStyle& st) {
    const BodyDims dm = DimsFor(st);
    auto set = [&](int g, double s0, double s1, double s2, const Eigen::Vector3d& pos,
                   const std::array<double, 3>& rgb) {
      m->geom_size[3 * g + 0] = s0;
      m->geom_size[3 * g + 1] = s1;
      m->geom_size[3 * g + 2] = s2;
      m->geom_pos[3 * g + 0] = pos.x();
      m->geom_pos[3 * g + 1] = pos.y();
      m->geom_pos[3 * g + 2] = pos.z();
      // the compiler marked zero-offset geoms "same frame as the body"; offsets change here
      m->geom_sameframe[g] = 0;
      for (int c = 0; c < 3; ++c) m->geom_rgba[4 * g + c] = static_cast<float>(rgb[c]);
      m->geom_rgba[4 * g + 3] = 1.0f;
      double rb;
      switch (m->geom_type[g]) {
        case mjGEOM_SPHERE: rb = s0; break;
        case mjGEOM_CAPSULE: rb = s0 + s1; break;
        case mjGEOM_BOX: rb = std::sqrt(s0 * s0 + s1 * s1 + s2 * s2); break;
        default: rb = std::max({s0, s1, s2}); break;
      }
      m->geom_rbound[g] = rb;
    };
    const Eigen::Vector3d o = Eigen::Vector3d::Zero();
    const double r = dm.head_radius;
    for (const PersonGeom& pg : geoms) {
      const int g = pg.id;
      switch (pg.seg) {
        case kSegPelvis:
          set(g, dm.r_pelvis_x, dm.r_pelvis_y, dm.r_pelvis_z, {0, 0, 0.03}, st.pants);
          break;
        case kSegTorso:
          if (pg.k == 0)  // chest: widest just under the shoulders
            set(g, dm.r_torso_x, dm.shoulder_half_width * 0.92, 0.30 * dm.torso_length,
                {0, 0, 0.68 * dm.torso_length}, st.shirt);
          else if (pg.k == 3)  // abdomen
            set(g, dm.r_torso_x * 0.95, dm.r_torso_y * 0.95, 0.26 * dm.torso_length,
                {0, 0, 0.36 * dm.torso_length}, st.shirt);
          else if (pg.k == 1)
            set(g, dm.r_upper_arm * 1.15, dm.shoulder_half_width, 0,
                {0, 0, dm.torso_length - dm.shoulder_drop}, st.shirt);
          else
            set(g, 0.045 * st.girth, 0.5 * dm.neck, 0, {0, 0, dm.torso_length + 0.4 * dm.neck},
                st.skin);
          break;
        case kSegHead:
          if (pg.k == 0)
            set(g, r, 0, 0, o, st.skin);
          else if (pg.k == 1)
            set(g, 1.02 * r, 1.04 * r, 0.92 * r, {-0.18 * r, 0, 0.16 * r}, st.hair);
          else
            set(g, 0.2 * r, 0, 0, {0.95 * r, 0, -0.12 * r}, st.skin);
          break;
        case kSegLeftUpperArm:
        case kSegRightUpperArm:
          set(g, dm.r_upper_arm, 0.5 * dm.upper_arm, 0, o, st.shirt);
          break;
        case kSegLeftForearm:
        case kSegRightForearm:
          set(g, dm.r_forearm, 0.5 * dm.forearm, 0, o, st.long_sleeves ? st.shirt : st.skin);
          break;
        case kSegLeftHand:
        case kSegRightHand:
          set(g, dm.r_hand, std::max(0.005, 0.5 * dm.hand - dm.r_hand), 0, o, st.skin);
          break;
        case kSegLeftThigh:
        case kSegRightThigh:
          set(g, dm.r_thigh, 0.5 * dm.thigh, 0, o, st.pants);
          break;
        case kSegLeftShin:
        case kSegRightShin:
          set(g, dm.r_shin, 0.5 * dm.shin, 0, o, st.pants);
          break;
        default:  // feet
          set(g, 0.5 * dm.foot_length, 0.05, 0.5 * dm.foot_height,
              {0.25 * dm.foot_length, 0, -0.5 * dm.foot_height}, st.shoes);
          break;
      }
    }
  }

  void SetMocap(int id, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
    mjtNum* pos = d->mocap_pos + 3 * id;
    mjtNum* quat = d->mocap_quat + 4 * id;
    pos[0] = p.x(), pos[1] = p.y(), pos[2] = p.z();
    quat[0] = q.w(), quat[1] = q.x(), quat[2] = q.y(), quat[3] = q.z();
  }

  void UpdatePerson() {
    GesturePhase phase;
    person.Evaluate(t, &pose, &phase);
    ForwardKinematics(person.dims(), pose, &skeleton);
    for (int s = 0; s < kNumSegments; ++s)
      SetMocap(seg_mocap[s], skeleton.seg_pos[s], skeleton.seg_quat[s]);
    PersonFootprint(person.dims(), skeleton, &footprint);
    info.phase = phase;
  }

  // the bystanders' animators and walkers for this episode
  void SetupBystanders(uint64_t seed) {
    walkers.clear();
    for (size_t i = 0; i < scenario.bystanders.size(); ++i) {
      const Bystander& b = scenario.bystanders[i];
      BystanderBody& body = others[i];
      ApplyStyle(body.geoms, b.style);
      const Gesture g = b.kind == BystanderKind::kGestureAway ? b.gesture : Gesture::kNone;
      body.anim = PersonAnimator(b.style, cfg.person, g, Distractor::kNone, b.pose, FollowPath{},
                                 Rng::Stream(seed, "sim.bystander.idle", i).NextU64());
      if (bystander_clip) body.anim.set_clip(bystander_clip, true);  // no effect on a gesturer
      body.walker = -1;
      if (b.kind == BystanderKind::kWalker) {
        Walker w;
        w.p = b.pose.translation();
        w.yaw = b.pose.theta;
        w.speed = b.speed;
        w.a = b.a;
        w.b = b.b;
        w.gait_phase = 0.0;
        body.walker = int(walkers.size());
        walkers.push_back(w);
      }
    }
  }

  // walkers take a step (advance), then every bystander's pose, skeleton and footprint
  void UpdateBystanders(bool advance) {
    if (advance && !walkers.empty()) {
      crowd.clear();
      const double c = std::cos(X_WR.theta), s = std::sin(X_WR.theta);
      crowd.push_back({cfg.robot.base_centre(X_WR),
                       Eigen::Vector2d(vel_achieved.v * c, vel_achieved.v * s),
                       cfg.robot.disc_radius()});
      crowd.push_back({pose.root.translation(),
                       Eigen::Vector2d((pose.root.x - X_WH_prev.x) / cfg.dt(),
                                       (pose.root.y - X_WH_prev.y) / cfg.dt()),
                       0.3});
      for (const BystanderBody& b : others)
        if (b.walker < 0) crowd.push_back({b.pose.root.translation(), Eigen::Vector2d::Zero(), 0.3});
      StepWalkers(walkers, crowd, layout, CrowdParams{}, t, cfg.dt());
    }
    for (size_t i = 0; i < others.size(); ++i) {
      BystanderBody& body = others[i];
      const Bystander& b = scenario.bystanders[i];
      if (b.kind == BystanderKind::kGestureAway) {
        // the gesture again every period: its onset is the last one before t
        const double k = std::max(0.0, std::floor((t - b.first_onset_s) / b.period_s));
        body.anim.set_onset(b.first_onset_s + k * b.period_s);
      }
      body.anim.Evaluate(t, &body.pose, nullptr);
      if (body.walker >= 0) {
        const Walker& w = walkers[size_t(body.walker)];
        body.pose.root = Pose2(w.p, w.yaw);  // a clip's limbs, the crowd model's root
        const double speed = w.v.norm();
        if (speed > 0.05 && !body.anim.clip())
          ApplyGait(w.gait_phase, 0.45 * std::min(1.0, speed / 1.1), &body.pose);
      }
      ForwardKinematics(body.anim.dims(), body.pose, &body.skeleton);
      for (int sg = 0; sg < kNumSegments; ++sg)
        SetMocap(body.seg_mocap[sg], body.skeleton.seg_pos[sg], body.skeleton.seg_quat[sg]);
      PersonFootprint(body.anim.dims(), body.skeleton, &body.footprint);
    }
  }

  void UpdateRobotMocap() {
    SetMocap(robot_mocap, Eigen::Vector3d(X_WR.x, X_WR.y, 0.0),
             Eigen::Quaterniond(Eigen::AngleAxisd(X_WR.theta, Eigen::Vector3d::UnitZ())));
  }

  void CastLidar() {
    const LidarConfig& L = cfg.lidar;
    const int planes = static_cast<int>(L.heights.size());
    const double c = std::cos(X_WR.theta), s = std::sin(X_WR.theta);
    const double ox = X_WR.x + c * L.forward, oy = X_WR.y + s * L.forward;
    size_t valid = 0;
    for (int p = 0; p < planes; ++p) {
      for (int b = 0; b < L.beams; ++b) {
        const double a = X_WR.theta + 2.0 * kPi * b / L.beams;
        const mjtNum pnt[3] = {ox, oy, L.heights[p]};
        const mjtNum vec[3] = {std::cos(a), std::sin(a), 0.0};
        int geomid = -1;
        double r = mj_ray(m, d, pnt, vec, lidar_groups, 1, -1, &geomid);
        // noise and dropout are drawn for every beam so the streams stay aligned
        const double noise = rng_lidar.Normal(0.0, 1.0);
        const bool drop = rng_lidar.Uniform01() < L.dropout;
        if (r >= 0) r += L.noise_std * noise;
        if (r < L.range_min || r > L.range_max) r = -1.0;
        if (drop) r = std::numeric_limits<double>::quiet_NaN();  // missing: unknown, not free
        ranges[size_t(p) * L.beams + b] = r;
        valid += !drop;
      }
    }
    obs.lidar_valid = double(valid) / double(std::max<size_t>(1, ranges.size()));
  }

  // the camera fault of this step: a burst in progress, or a new one (a Poisson process); the
  // stream is drawn only when faults are on, so a world without them is unchanged
  void UpdateCameraFault() {
    const CameraFaultsConfig& f = cfg.camera.faults;
    if (f.rate_hz <= 0 || step == 0) return;
    if (!camera_fault.empty() && t < camera_fault_until) return;
    camera_fault.clear();
    if (rng_camera_faults.Uniform01() >= 1.0 - std::exp(-f.rate_hz * cfg.dt())) return;
    camera_fault = f.kinds[size_t(rng_camera_faults.UniformInt(0, int64_t(f.kinds.size()) - 1))];
    camera_fault_until = t + rng_camera_faults.Uniform(f.duration_s[0], f.duration_s[1]);
  }

  // renders this step's frame, or what the injected fault leaves in its place
  void Capture() {
    UpdateCameraFault();
    if (camera_fault == "drop") return;  // no new frame: image and stamp stay
    obs.frame_t = t;
    if (camera_fault == "freeze") return;  // the old image with a fresh stamp
    if (camera_fault == "black")
      std::fill(obs.rgb.begin(), obs.rgb.end(), uint8_t(0));
    else
      Render();
  }

  void Render() {
    egl->MakeCurrent();
    mjv_updateScene(m, d, &opt, nullptr, &cam, mjCAT_ALL, &scn);
    const int n = cfg.camera.resolution;
    const mjrRect vp = {0, 0, n, n};
    mjr_render(vp, &scn, &con);
    mjr_readPixels(pixels.data(), nullptr, vp, &con);
    // OpenGL rows are bottom-up; the observation's row 0 is the top
    const size_t row = size_t(n) * 3;
    for (int y = 0; y < n; ++y)
      std::memcpy(obs.rgb.data() + size_t(y) * row, pixels.data() + size_t(n - 1 - y) * row, row);
  }

  // signed distance from the robot's base to a person's body footprint (<= 0: contact)
  static double FootprintClearance(const geom2::Rect& base,
                                   const std::array<Footprint, kNumSegments>& body) {
    double best = 1e300;
    for (const Footprint& f : body)
      best = std::min(best, geom2::RectSegment(base, f.a, f.b) - f.radius);
    return best;
  }

  void Clearances() {
    const geom2::Rect base{cfg.robot.base_centre(X_WR), 0.5 * cfg.robot.length,
                           0.5 * cfg.robot.width, X_WR.theta};
    const double best = FootprintClearance(base, footprint);
    info.person_clearance = std::max(0.0, best);
    info.collision_person = best <= 0.0;
    info.collision_bystander = false;
    for (size_t i = 0; i < others.size(); ++i) {
      const double b = FootprintClearance(base, others[i].footprint);
      info.bystanders[i].clearance = std::max(0.0, b);
      info.bystanders[i].collision = b <= 0.0;
      info.collision_bystander = info.collision_bystander || b <= 0.0;
    }
    double best_s = 1e300;
    int arg = -1;
    for (size_t i = 0; i < layout.obstacles.size(); ++i) {
      const StaticObstacle& o = layout.obstacles[i];
      const double dist =
          o.kind == StaticObstacle::Kind::kCircle
              ? geom2::RectSegment(base, o.centre, o.centre) - o.radius
              : geom2::RectRect(base, geom2::Rect{o.centre, o.half_x, o.half_y, o.yaw});
      if (dist < best_s) best_s = dist, arg = static_cast<int>(i);
    }
    info.static_clearance = std::max(0.0, best_s);
    info.nearest_obstacle = arg;
    info.collision_static = best_s <= 0.0;
    info.collision = info.collision_person || info.collision_static || info.collision_bystander;
    ever_collided = ever_collided || info.collision;
  }

  void Sense() {
    auto t0 = Clock::now();
    mj_kinematics(m, d);
    mj_camlight(m, d);
    auto t1 = Clock::now();
    if (cfg.lidar.enabled) CastLidar();
    auto t2 = Clock::now();
    if (cfg.lidar.enabled)
      ScanToOccupancy(ranges, static_cast<int>(cfg.lidar.heights.size()), cfg.lidar.beams,
                      cfg.lidar.range_max, cfg.lidar.forward, &obs.occupancy);
    auto t3 = Clock::now();
    if (render_ready) Capture();
    auto t4 = Clock::now();
    timings.kinematics_ms = Ms(t0, t1);
    timings.lidar_ms = Ms(t1, t2);
    timings.occupancy_ms = Ms(t2, t3);
    timings.render_ms = Ms(t3, t4);
  }

  // the low-dimensional sensors, by name (sim.sensors): each sets its observation channel. A
  // new sensor is one entry here.
  struct Sensor {
    std::string_view name;
    void (*sense)(Impl& w);
  };
  static std::span<const Sensor> Sensors() {
    static const Sensor table[] = {
        {"odometry",
         [](Impl& w) {
           const float values[2] = {float(w.vel_achieved.v), float(w.vel_achieved.w)};
           const float mirror[2] = {1.f, -1.f};  // a yaw rate turns the other way in the mirror
           SetChannel(&w.obs.channels, "odometry", values, mirror);
         }},
        {"heading",
         [](Impl& w) {
           // the odometry heading since the episode began, unwrapped: one CCW turn reads 2 pi
           const float value = float(w.heading), mirror = -1.f;
           SetChannel(&w.obs.channels, "heading", std::span<const float>(&value, 1),
                      std::span<const float>(&mirror, 1));
         }},
        {"bumper",
         [](Impl& w) {
           const float contact = w.info.collision ? 1.f : 0.f;
           SetChannel(&w.obs.channels, "bumper", std::span<const float>(&contact, 1));
         }},
    };
    return table;
  }
  std::vector<void (*)(Impl&)> sensing;  // the sensors of cfg.sensors, in its order

  // cfg.sensors to their functions; throws naming an unknown or repeated sensor
  void ResolveSensors() {
    sensing.clear();
    for (size_t i = 0; i < cfg.sensors.size(); ++i) {
      const std::string& name = cfg.sensors[i];
      Require(std::find(cfg.sensors.begin(), cfg.sensors.begin() + long(i), name) ==
                  cfg.sensors.begin() + long(i),
              "sim.sensors: '{}' is listed twice", name);
      const auto table = Sensors();
      auto it = std::find_if(table.begin(), table.end(),
                             [&](const Sensor& s) { return s.name == name; });
      if (it == table.end()) {
        std::string known;
        for (const Sensor& s : table) known += (known.empty() ? "" : ", ") + std::string(s.name);
        Fail("sim.sensors: unknown sensor '{}' (known: {})", name, known);
      }
      sensing.push_back(it->sense);
    }
  }

  // the sensors' channels (after Clearances: the bumper reads the contact)
  void SenseChannels() {
    for (auto* sense : sensing) sense(*this);
  }

  void FillInfo() {
    obs.step = step;
    obs.t = t;
    obs.pose = X_WR;
    obs.goal = scenario.goal;
    obs.velocity = vel_achieved;
    info.step = step;
    info.t = t;
    info.X_WR = X_WR;
    info.robot_velocity = vel_achieved;
    info.X_WH = pose.root;
    info.person_velocity_W =
        step == 0 ? Eigen::Vector2d::Zero()
                  : Eigen::Vector2d((pose.root.x - X_WH_prev.x) / cfg.dt(),
                                    (pose.root.y - X_WH_prev.y) / cfg.dt());
    info.keypoints_W = skeleton.keypoints;
    info.num_bystanders = int(others.size());
    for (size_t i = 0; i < others.size(); ++i) {
      const Pose2& r = others[i].pose.root;
      info.bystanders[i].X_WH = r;
      info.bystanders[i].velocity_W =
          step == 0 ? Eigen::Vector2d::Zero()
                    : Eigen::Vector2d((r.x - others[i].prev_root.x) / cfg.dt(),
                                      (r.y - others[i].prev_root.y) / cfg.dt());
    }
    info.gesture = scenario.gesture;
    info.distractor = scenario.distractor;
    info.robot_moving_t = t_moving;
    info.gesture_onset_t = person.onset();
    Clearances();
    SenseChannels();
    info.ever_collided = ever_collided;
    info.goal_distance = (X_WR.translation() - scenario.goal).norm();
    info.at_goal = info.goal_distance <= scenario.goal_radius;
    if (scenario.gesture == Gesture::kFollow) {
      info.end_region_centre = scenario.follow_end;
      info.end_region_radius = scenario.follow_end_radius;
      info.person_in_end_region =
          (pose.root.translation() - scenario.follow_end).norm() <= scenario.follow_end_radius;
      info.robot_in_end_region =
          (X_WR.translation() - scenario.follow_end).norm() <= scenario.follow_end_radius;
    } else {
      info.end_region_centre = Eigen::Vector2d::Zero();
      info.end_region_radius = 0.0;
      info.person_in_end_region = info.robot_in_end_region = false;
    }
  }
};

World::World(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;
World::~World() = default;

World World::Create(const SimConfig& config) {
  InstallMujocoHandlers();
  ValidateConfig(config);
  auto impl = std::make_unique<Impl>();
  impl->cfg = config;
  impl->ResolveSensors();
  impl->BuildModel(config.room);
  impl->ranges.assign(config.lidar.heights.size() * size_t(config.lidar.beams), -1.0);
  impl->obs.occupancy = MakeEgocentricGrid(config.occupancy);
  impl->obs.image_size = config.camera.enabled ? config.camera.resolution : 0;
  impl->obs.rgb.assign(size_t(impl->obs.image_size) * impl->obs.image_size * 3, 0);
  if (!config.person.bvh.empty())
    impl->clip = std::make_shared<const BvhMotion>(
        Retarget(ReadBvh(config.person.bvh), ParseBvhUnits(config.person.bvh_units)));
  if (!config.person.bystander_bvh.empty())
    impl->bystander_clip = std::make_shared<const BvhMotion>(Retarget(
        ReadBvh(config.person.bystander_bvh), ParseBvhUnits(config.person.bvh_units)));
  return World(std::move(impl));
}

const Observation& World::Reset(const Scenario& sc, uint64_t seed) {
  Impl& w = *impl_;
  // a different room means a different model (and renderer context)
  // ... and so does a different number of bystanders
  if (!(sc.room == w.room) || int(sc.bystanders.size()) != w.model_bystanders)
    w.BuildModel(sc.room, int(std::min<size_t>(sc.bystanders.size(), kMaxBystanders + 1)));
  ValidateScenario(sc, w.cfg.robot, w.layout);
  w.scenario = sc;
  w.ApplyStyle(w.person_geoms, sc.style);
  const FollowPath follow = MakeFollowPath(sc.person.translation(), sc.person.theta, sc.follow_end,
                                           sc.style.arc_radius);
  w.person = PersonAnimator(sc.style, w.cfg.person, sc.gesture, sc.distractor, sc.person, follow,
                            seed);
  if (w.clip) w.person.set_clip(w.clip, w.cfg.person.bvh_loop);
  w.rng_lidar = Rng::Stream(seed, "sim.lidar");
  w.rng_act = Rng::Stream(seed, "sim.actuation");
  w.rng_camera_faults = Rng::Stream(seed, "sim.camera_faults");
  w.camera_fault.clear();
  w.X_WR = sc.start;
  w.vel_state = w.vel_achieved = Twist{};
  w.heading = 0.0;
  w.step = 0;
  w.t = 0.0;
  w.t_moving = -1.0;
  w.ever_collided = false;
  w.has_episode = true;
  w.info = StepInfo{};
  auto t0 = Clock::now();
  w.UpdateRobotMocap();
  w.UpdatePerson();
  w.X_WH_prev = w.pose.root;
  w.SetupBystanders(seed);
  w.UpdateBystanders(false);
  for (BystanderBody& b : w.others) b.prev_root = b.pose.root;
  w.Sense();
  w.FillInfo();
  w.timings.total_ms = Ms(t0, Clock::now());
  return w.obs;
}

void World::SetActuationNoise(double v_std, double w_std) {
  Require(std::isfinite(v_std) && std::isfinite(w_std) && v_std >= 0 && w_std >= 0,
          "actuation noise must be finite and >= 0, got v {} w {}", v_std, w_std);
  impl_->cfg.robot.noise_v_std = v_std;
  impl_->cfg.robot.noise_w_std = w_std;
}

const Observation& World::Step(const Twist& command, StepInfo* info) {
  Impl& w = *impl_;
  Require(w.has_episode, "World::Step called before Reset");
  const auto t0 = Clock::now();
  timespec cpu0;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &cpu0);
  const RobotConfig& rb = w.cfg.robot;
  const double dt = w.cfg.dt();
  // command: a non-finite one is a stop; then speed and acceleration limits
  Twist cmd = command.IsFinite() ? command : Twist{};
  cmd.v = std::clamp(cmd.v, rb.v_min, rb.v_max);
  cmd.w = std::clamp(cmd.w, -rb.w_max, rb.w_max);
  Twist& vs = w.vel_state;
  vs.v = std::clamp(cmd.v, vs.v - rb.a_max * dt, vs.v + rb.a_max * dt);
  vs.w = std::clamp(cmd.w, vs.w - rb.alpha_max * dt, vs.w + rb.alpha_max * dt);
  // actuation noise on what the wheels achieve
  const double nv = w.rng_act.Normal(), nw = w.rng_act.Normal();
  Twist& va = w.vel_achieved;
  va.v = vs.v + (vs.v != 0.0 ? rb.noise_v_std * nv : 0.0);
  va.w = vs.w + (vs.w != 0.0 || vs.v != 0.0 ? rb.noise_w_std * nw : 0.0);
  // exact unicycle integration over dt
  Pose2& X = w.X_WR;
  w.heading += va.w * dt;
  if (std::abs(va.w) < 1e-9) {
    X.x += va.v * dt * std::cos(X.theta);
    X.y += va.v * dt * std::sin(X.theta);
  } else {
    const double th1 = X.theta + va.w * dt;
    X.x += va.v / va.w * (std::sin(th1) - std::sin(X.theta));
    X.y -= va.v / va.w * (std::cos(th1) - std::cos(X.theta));
    X.theta = WrapAngle(th1);
  }
  w.step += 1;
  w.t = w.step * dt;
  // the gesture starts once the robot has started moving, plus the participant's delay
  if (w.t_moving < 0 && std::abs(va.v) > rb.moving_threshold) {
    w.t_moving = w.t;
    w.person.set_onset(w.t + w.scenario.style.onset_delay);
  }
  const auto t1 = Clock::now();
  w.X_WH_prev = w.pose.root;
  for (BystanderBody& b : w.others) b.prev_root = b.pose.root;
  w.UpdateRobotMocap();
  w.UpdatePerson();
  w.UpdateBystanders(true);
  const auto t2 = Clock::now();
  w.Sense();
  const auto t3 = Clock::now();
  w.FillInfo();
  const auto t4 = Clock::now();
  w.timings.person_ms = Ms(t1, t2);
  w.timings.info_ms = Ms(t3, t4);
  w.timings.total_ms = Ms(t0, t4);
  timespec cpu1;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &cpu1);
  w.timings.cpu_ms = (cpu1.tv_sec - cpu0.tv_sec) * 1e3 + (cpu1.tv_nsec - cpu0.tv_nsec) * 1e-6;
  if (info) *info = w.info;
  return w.obs;
}

const Observation& World::observation() const { return impl_->obs; }
const StepInfo& World::info() const { return impl_->info; }
const StepTimings& World::timings() const { return impl_->timings; }
const SimConfig& World::config() const { return impl_->cfg; }
const Scenario& World::scenario() const { return impl_->scenario; }
const SceneLayout& World::layout() const { return impl_->layout; }
const PersonAnimator& World::person() const { return impl_->person; }
const PersonPose& World::bystander_pose(int i) const {
  Require(i >= 0 && i < int(impl_->others.size()), "bystander {} of {}", i, impl_->others.size());
  return impl_->others[size_t(i)].pose;
}
const std::vector<double>& World::ranges() const { return impl_->ranges; }
const std::string& World::scene_xml() const { return impl_->xml; }

}  // namespace g2p::sim
