// gesture2path._core: the C++ simulator, policies, judge, dataset and study for Python (pybind11).
// The Python package (python/gesture2path/__init__.py) wraps these in a Gymnasium-style API; this
// file only converts between numpy and the C++ types. Every g2p::Error becomes a Python
// exception with the C++ message (RuntimeError; ValueError for bad arguments).

#include <fmt/format.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <span>
#include <thread>
#include <cmath>
#include <cstring>

#include "g2p/core/config.h"
#include "g2p/core/error.h"
#include "g2p/data/dataset.h"
#include "g2p/eval/env.h"
#include "g2p/eval/policies.h"
#include "g2p/eval/study.h"
#include "g2p/expert/truth.h"
#include "g2p/model/predictor.h"
#include "g2p/policy/gesture2path_policy.h"
#include "g2p/sim/lidar.h"
#include "g2p/sim/scene.h"

namespace py = pybind11;
using namespace g2p;

namespace {

// ---- numpy helpers (one copy each way) ----

template <class T>
py::array_t<T> Array(std::vector<py::ssize_t> shape, const T* data) {
  py::array_t<T> a(shape);
  if (a.size() > 0) std::memcpy(a.mutable_data(), data, sizeof(T) * size_t(a.size()));
  return a;
}

py::array_t<double> Vec(std::initializer_list<double> v) {
  return Array<double>({py::ssize_t(v.size())}, std::data(v));
}

template <class T>
py::array_t<T, py::array::c_style | py::array::forcecast> Input(const py::handle& h,
                                                               const char* what) {
  try {
    return py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(h);
  } catch (const py::error_already_set&) {
    throw py::value_error(fmt::format("{}: not convertible to an array", what));
  }
}

std::array<double, 2> Pair(const py::handle& h, const char* what) {
  auto a = Input<double>(h, what);
  if (!a || a.size() != 2) {
    std::string shape;
    for (py::ssize_t i = 0; a && i < a.ndim(); ++i) shape += (i ? ", " : "") + std::to_string(a.shape(i));
    throw py::value_error(fmt::format("{} must have 2 values, got shape ({})", what, shape));
  }
  return {a.data()[0], a.data()[1]};
}

py::dict ObsToDict(const sim::Observation& o) {
  py::dict d;
  d["rgb"] = Array<uint8_t>({o.image_size, o.image_size, 3}, o.rgb.data());
  d["occupancy"] = Array<int8_t>({o.occupancy.height(), o.occupancy.width()},
                                 o.occupancy.data().data());
  d["pose"] = Vec({o.pose.x, o.pose.y, o.pose.theta});
  d["goal"] = Vec({o.goal.x(), o.goal.y()});
  d["velocity"] = Vec({o.velocity.v, o.velocity.w});
  d["t"] = o.t;
  d["step"] = o.step;
  d["frame_t"] = o.frame_t;          // capture time of rgb (older than t when frames drop)
  d["lidar_valid"] = o.lidar_valid;  // fraction of the scan's beams with a valid reading
  for (const Channel& c : o.channels)  // the low-dimensional sensors, one key each
    d[py::str(c.name)] = Array<float>({py::ssize_t(c.values.size())}, c.values.data());
  return d;
}

// numpy observation -> the C++ Observation, with the grid geometry of the sim config
void DictToObs(const py::dict& d, const sim::SimConfig& sim, sim::Observation* o) {
  for (const char* key : {"rgb", "occupancy", "pose", "goal"})
    if (!d.contains(key)) throw py::value_error(fmt::format("observation has no '{}'", key));
  auto rgb = Input<uint8_t>(d["rgb"], "observation 'rgb'");
  if (rgb.ndim() != 3 || rgb.shape(0) != rgb.shape(1) || rgb.shape(2) != 3)
    throw py::value_error("observation 'rgb' must be (H, H, 3) uint8");
  o->image_size = int(rgb.shape(0));
  o->rgb.assign(rgb.data(), rgb.data() + rgb.size());
  auto grid = Input<int8_t>(d["occupancy"], "observation 'occupancy'");
  if (grid.ndim() != 2 || grid.shape(0) != grid.shape(1))
    throw py::value_error("observation 'occupancy' must be (G, G) int8 (0 free, 100 occupied, -1 unknown)");
  const int g = int(grid.shape(0));
  if (o->occupancy.width() != g) {
    sim::OccupancyConfig layout = sim.occupancy;  // the world's egocentric layout, this size
    layout.size = g;
    o->occupancy = sim::MakeEgocentricGrid(layout);
  }
  std::memcpy(o->occupancy.mutable_data().data(), grid.data(), size_t(grid.size()));
  auto pose = Input<double>(d["pose"], "observation 'pose'");
  if (pose.size() != 3) throw py::value_error("observation 'pose' must be (x, y, theta)");
  o->pose = Pose2(pose.data()[0], pose.data()[1], pose.data()[2]);
  const auto goal = Pair(d["goal"], "observation 'goal'");
  o->goal = {goal[0], goal[1]};
  if (d.contains("velocity")) {
    const auto v = Pair(d["velocity"], "observation 'velocity'");
    o->velocity = {v[0], v[1]};
  }
  // every further key with a 1-D array of numbers is an observation channel (as ObsToDict gives)
  for (const auto& [key, value] : d) {
    const std::string name = py::str(key);
    if (IsReservedChannelName(name) || !py::isinstance<py::array>(value)) continue;
    const auto a = Input<float>(value, ("observation '" + name + "'").c_str());
    if (a.ndim() != 1) continue;
    SetChannel(&o->channels, name, std::span<const float>(a.data(), size_t(a.size())));
  }
  o->t = d.contains("t") ? d["t"].cast<double>() : 0.0;
  o->step = d.contains("step") ? d["step"].cast<int64_t>() : 0;
  // a frame without a stamp is taken as fresh, a scan without a count as whole
  o->frame_t = d.contains("frame_t") ? d["frame_t"].cast<double>() : o->t;
  o->lidar_valid = d.contains("lidar_valid") ? d["lidar_valid"].cast<double>() : 1.0;
}

py::array_t<double> Points(const std::vector<Eigen::Vector2d>& pts) {
  py::array_t<double> a({py::ssize_t(pts.size()), py::ssize_t(2)});
  auto m = a.mutable_unchecked<2>();
  for (size_t i = 0; i < pts.size(); ++i) {
    m(i, 0) = pts[i].x();
    m(i, 1) = pts[i].y();
  }
  return a;
}

py::dict RecordToDict(const policy::StepRecord& r) {
  py::dict d;
  d["command"] = Vec({r.command.v, r.command.w});
  d["mpc_status"] = std::string(mpc::ToString(r.mpc_status));
  d["target"] = Vec({r.target_W.x(), r.target_W.y()});
  d["predicted"] = r.predicted;
  d["fallback"] = r.fallback;
  d["reason"] = r.reason;
  d["predicted_path"] = Points(r.predicted_path_W);
  d["planned"] = Points(r.planned_W);
  d["net_ms"] = r.net_ms;
  d["mpc_ms"] = r.mpc_ms;
  return d;
}

py::dict InfoToDict(const sim::StepInfo& i) {
  py::dict d;
  d["person_pose"] = Vec({i.X_WH.x, i.X_WH.y, i.X_WH.theta});
  d["person_velocity"] = Vec({i.person_velocity_W.x(), i.person_velocity_W.y()});
  py::array_t<double> kp({py::ssize_t(i.keypoints_W.size()), py::ssize_t(3)});
  auto m = kp.mutable_unchecked<2>();
  for (size_t k = 0; k < i.keypoints_W.size(); ++k)
    for (int c = 0; c < 3; ++c) m(k, c) = i.keypoints_W[k][c];
  d["keypoints"] = kp;
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (int k = 0; k < sim::kNumKeypoints; ++k) v.emplace_back(sim::KeypointName(k));
    return v;
  }();
  d["keypoint_names"] = names;
  d["gesture"] = std::string(GestureName(i.gesture));
  d["distractor"] = std::string(sim::DistractorName(i.distractor));
  d["phase"] = std::string(sim::PhaseName(i.phase));
  d["gesture_onset_s"] = i.gesture_onset_t;
  d["person_clearance"] = i.person_clearance;
  d["static_clearance"] = i.static_clearance;
  d["collision"] = i.collision;
  d["ever_collided"] = i.ever_collided;
  d["goal_distance"] = i.goal_distance;
  d["at_goal"] = i.at_goal;
  d["end_region"] = Vec({i.end_region_centre.x(), i.end_region_centre.y(), i.end_region_radius});
  // the other people in the room (scenario.bystanders): K rows, K = 0 without them
  const py::ssize_t k = i.num_bystanders;
  py::array_t<double> poses({k, py::ssize_t(3)}), vel({k, py::ssize_t(2)}), clear({k});
  auto bp = poses.mutable_unchecked<2>();
  auto bv = vel.mutable_unchecked<2>();
  auto bc = clear.mutable_unchecked<1>();
  for (py::ssize_t b = 0; b < k; ++b) {
    const sim::BystanderInfo& o = i.bystanders[size_t(b)];
    bp(b, 0) = o.X_WH.x, bp(b, 1) = o.X_WH.y, bp(b, 2) = o.X_WH.theta;
    bv(b, 0) = o.velocity_W.x(), bv(b, 1) = o.velocity_W.y();
    bc(b) = o.clearance;
  }
  d["bystanders"] = poses;
  d["bystander_velocities"] = vel;
  d["bystander_clearances"] = clear;
  d["collision_bystander"] = i.collision_bystander;
  return d;
}

py::object Json(const nlohmann::ordered_json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

py::array_t<uint8_t> ImageArray(const Image& img) {
  return Array<uint8_t>({img.height, img.width, img.channels}, img.pixels.data());
}

// ---- config ----

struct Config {
  eval::ProjectConfig cfg;
  std::vector<std::string> files, overrides;
};

Config LoadProject(const std::vector<std::string>& files, const std::vector<std::string>& overrides) {
  return {LoadConfig<eval::ProjectConfig>(files, overrides), files, overrides};
}

// ---- policies ----

// a C++ policy for Python; the expert is bound to an Env (it reads the simulator's truth)
struct PyPolicy {
  std::unique_ptr<policy::Policy> p;
  sim::SimConfig sim;
  sim::Observation obs;  // reused conversion buffer
  eval::Env* env = nullptr;  // privileged policies only

  void Reset(const py::handle& goal, uint64_t seed) {
    if (auto* priv = dynamic_cast<policy::PrivilegedPolicy*>(p.get())) {
      Require(env != nullptr && env->started(), "{}: needs the Env it was made with, reset first",
              p->name());
      p->Reset(env->scenario().goal, env->seed());
      priv->ResetWithScenario(env->scenario(), env->seed());
      return;
    }
    const auto g = Pair(goal, "goal");
    p->Reset({g[0], g[1]}, seed);
  }
  py::array_t<double> Act(const py::object& observation) {
    Twist cmd;
    if (auto* priv = dynamic_cast<policy::PrivilegedPolicy*>(p.get())) {
      Require(env != nullptr && env->started() && !env->done(),
              "{}: acts on its Env's running episode", p->name());
      priv->Observe(env->info());
      cmd = p->Act(env->observation());
    } else {
      if (!py::isinstance<py::dict>(observation))
        throw py::value_error("act(obs): obs must be the observation dict of Env.step/reset");
      DictToObs(observation.cast<py::dict>(), sim, &obs);
      cmd = p->Act(obs);
    }
    return Vec({cmd.v, cmd.w});
  }
};

// a Python callable as a study policy: fn(obs) -> (v, w); an optional fn.reset(obs, info) gets
// {"goal"} and {"seed"} before each trial, as the package's policies take them
class CallablePolicy : public policy::Policy {
 public:
  CallablePolicy(std::string name, py::object fn) : name_(std::move(name)), fn_(std::move(fn)) {}
  ~CallablePolicy() override {
    py::gil_scoped_acquire gil;
    fn_ = py::object();
  }
  std::string name() const override { return name_; }
  void Reset(const Eigen::Vector2d& goal_W, uint64_t seed) override {
    record_ = {};
    py::gil_scoped_acquire gil;
    if (!py::hasattr(fn_, "reset")) return;
    py::dict obs, info;
    obs["goal"] = Vec({goal_W.x(), goal_W.y()});
    info["seed"] = seed;
    fn_.attr("reset")(obs, info);
  }
  Twist Act(const sim::Observation& obs) override {
    py::gil_scoped_acquire gil;
    const py::object out = fn_(ObsToDict(obs));
    const auto a = Pair(out, fmt::format("policy '{}' returned an action that", name_).c_str());
    record_.t = obs.t;
    record_.command = {a[0], a[1]};
    record_.target_W = obs.goal;
    return record_.command;
  }
  const policy::StepRecord& record() const override { return record_; }

 private:
  std::string name_;
  py::object fn_;
  policy::StepRecord record_;
};

// ---- judge from a trajectory dict ----

py::dict JudgeTrajectory(const py::dict& tr, const Config& config) {
  auto need = [&](const char* key) {
    if (!tr.contains(key)) throw py::value_error(fmt::format("trajectory has no '{}'", key));
    return tr[key];
  };
  judge::JudgeInput in;
  in.gesture = ParseGesture(need("gesture").cast<std::string>());
  auto t = Input<double>(need("t"), "trajectory 't'");
  auto robot = Input<double>(need("robot"), "trajectory 'robot'");
  auto person = Input<double>(need("person"), "trajectory 'person'");
  const py::ssize_t n = t.size();
  if (robot.ndim() != 2 || robot.shape(0) != n || robot.shape(1) != 3)
    throw py::value_error("trajectory 'robot' must be (N, 3) poses for the N times 't'");
  if (person.ndim() != 2 || person.shape(0) != n || person.shape(1) != 3)
    throw py::value_error("trajectory 'person' must be (N, 3) poses for the N times 't'");
  for (py::ssize_t i = 0; i < n; ++i) {
    in.robot.t.push_back(t.data()[i]);
    in.robot.X_WR.emplace_back(robot.at(i, 0), robot.at(i, 1), robot.at(i, 2));
    in.person.X_WH.emplace_back(person.at(i, 0), person.at(i, 1), person.at(i, 2));
  }
  in.person.t = in.robot.t;
  if (tr.contains("bystanders")) {  // optional: (K, N, 3) poses of the other people
    auto by = Input<double>(tr["bystanders"], "trajectory 'bystanders'");
    if (by.ndim() != 3 || by.shape(1) != n || by.shape(2) != 3)
      throw py::value_error("trajectory 'bystanders' must be (K, N, 3) poses for the N times 't'");
    for (py::ssize_t b = 0; b < by.shape(0); ++b) {
      judge::PersonTrack track;
      track.t = in.robot.t;
      for (py::ssize_t i = 0; i < n; ++i)
        track.X_WH.emplace_back(by.at(b, i, 0), by.at(b, i, 1), by.at(b, i, 2));
      in.bystanders.push_back(std::move(track));
    }
  }
  auto start = Input<double>(need("start"), "trajectory 'start'");
  if (start.size() != 3) throw py::value_error("trajectory 'start' must be (x, y, theta)");
  in.start = Pose2(start.data()[0], start.data()[1], start.data()[2]);
  const auto goal = Pair(need("goal"), "trajectory 'goal'");
  in.goal = {goal[0], goal[1]};
  in.gesture_start_s = tr.contains("gesture_start_s") ? tr["gesture_start_s"].cast<double>() : 0.0;
  expert::SetJudgeScene(sim::MakeLayout(config.cfg.sim.room), config.cfg.sim.robot, 0.25, &in);
  std::vector<double> speeds;
  if (tr.contains("speeds")) {
    auto s = Input<double>(tr["speeds"], "trajectory 'speeds'");
    speeds.assign(s.data(), s.data() + s.size());
  }
  const eval::MeasuredEpisode m = eval::Measure(std::move(in), std::move(speeds), config.cfg);
  py::dict out;
  out["verdict"] = Json(judge::ToJson(m.verdict));
  out["metrics"] = Json(eval::ToJson(m.metrics));
  out["answer"] = std::string(judge::AnswerOf(m.input, m.verdict, config.cfg.judge));
  return out;
}

// the Env's finished episode in the judge's trajectory form
py::dict Trajectory(const eval::Env& env) {
  const eval::MeasuredEpisode& m = env.Measured();
  const judge::JudgeInput& in = m.input;
  const size_t n = in.robot.t.size();
  py::array_t<double> robot({py::ssize_t(n), py::ssize_t(3)}), person({py::ssize_t(n), py::ssize_t(3)});
  auto r = robot.mutable_unchecked<2>();
  auto p = person.mutable_unchecked<2>();
  for (size_t i = 0; i < n; ++i) {
    r(i, 0) = in.robot.X_WR[i].x, r(i, 1) = in.robot.X_WR[i].y, r(i, 2) = in.robot.X_WR[i].theta;
    p(i, 0) = in.person.X_WH[i].x, p(i, 1) = in.person.X_WH[i].y, p(i, 2) = in.person.X_WH[i].theta;
  }
  py::dict d;
  d["t"] = Array<double>({py::ssize_t(n)}, in.robot.t.data());
  d["robot"] = robot;
  d["person"] = person;
  const py::ssize_t k = py::ssize_t(in.bystanders.size());
  py::array_t<double> by({k, py::ssize_t(n), py::ssize_t(3)});
  auto b = by.mutable_unchecked<3>();
  for (py::ssize_t j = 0; j < k; ++j)
    for (size_t i = 0; i < n; ++i) {
      const Pose2& q = in.bystanders[size_t(j)].X_WH[i];
      b(j, py::ssize_t(i), 0) = q.x, b(j, py::ssize_t(i), 1) = q.y, b(j, py::ssize_t(i), 2) = q.theta;
    }
  d["bystanders"] = by;
  d["speeds"] = Array<double>({py::ssize_t(m.speeds.size())}, m.speeds.data());
  d["start"] = Vec({in.start.x, in.start.y, in.start.theta});
  d["goal"] = Vec({in.goal.x(), in.goal.y()});
  d["gesture"] = std::string(GestureName(in.gesture));
  d["gesture_start_s"] = in.gesture_start_s;
  return d;
}

// ---- dataset ----

py::dict WindowToDict(const data::Window& w, const data::WindowShape& s) {
  py::dict d;
  d["rgb"] = Array<uint8_t>({s.k, s.image_size, s.image_size, 3}, w.rgb.data());
  d["occupancy"] = Array<int8_t>({s.k, s.grid_size, s.grid_size}, w.occupancy.data());
  d["tau"] = Array<float>({2}, w.tau.data());
  d["deltas"] = Array<float>({s.l, 2}, w.deltas.data());
  d["inputs"] = Array<float>({s.k, s.input_dim()}, w.inputs.data());
  d["gesture"] = w.gesture;
  d["since_onset_s"] = w.since_onset_s;
  return d;
}

// windows `indices` stacked into (B, ...) arrays, read by `threads` threads without the GIL
py::dict WindowBatch(const data::Hdf5Windows& w, const std::vector<int64_t>& indices, int threads) {
  const auto s = w.shape();
  const py::ssize_t b = py::ssize_t(indices.size());
  for (const int64_t i : indices)
    if (i < 0 || i >= w.size())
      throw py::index_error(fmt::format("window {} outside [0, {})", i, w.size()));
  py::array_t<uint8_t> rgb({b, py::ssize_t(s.k), py::ssize_t(s.image_size), py::ssize_t(s.image_size), py::ssize_t(3)});
  py::array_t<int8_t> grid({b, py::ssize_t(s.k), py::ssize_t(s.grid_size), py::ssize_t(s.grid_size)});
  py::array_t<float> tau({b, py::ssize_t(2)}), deltas({b, py::ssize_t(s.l), py::ssize_t(2)});
  py::array_t<float> inputs({b, py::ssize_t(s.k), py::ssize_t(s.input_dim())});
  float* in_p = inputs.mutable_data();
  const size_t in_n = size_t(s.k) * size_t(s.input_dim());
  uint8_t* rgb_p = rgb.mutable_data();
  int8_t* grid_p = grid.mutable_data();
  float* tau_p = tau.mutable_data();
  float* d_p = deltas.mutable_data();
  const size_t rgb_n = size_t(s.k) * s.image_size * s.image_size * 3;
  const size_t grid_n = size_t(s.k) * s.grid_size * s.grid_size;
  const size_t d_n = size_t(s.l) * 2;
  {
    py::gil_scoped_release release;
    std::atomic<size_t> next{0};
    std::exception_ptr error;
    std::mutex error_mutex;
    auto work = [&] {
      data::Window win;
      for (size_t j; (j = next++) < indices.size();) {
        try {
          w.Get(indices[j], &win);
        } catch (...) {
          std::lock_guard<std::mutex> lock(error_mutex);
          if (!error) error = std::current_exception();
          return;
        }
        std::memcpy(rgb_p + j * rgb_n, win.rgb.data(), rgb_n);
        std::memcpy(grid_p + j * grid_n, win.occupancy.data(), grid_n);
        tau_p[2 * j] = win.tau[0];
        tau_p[2 * j + 1] = win.tau[1];
        std::memcpy(d_p + j * d_n, win.deltas.data(), d_n * sizeof(float));
        std::memcpy(in_p + j * in_n, win.inputs.data(), in_n * sizeof(float));
      }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < std::max(1, threads); ++t) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
    if (error) std::rethrow_exception(error);
  }
  py::dict d;
  d["rgb"] = rgb, d["occupancy"] = grid, d["tau"] = tau, d["deltas"] = deltas;
  d["inputs"] = inputs;
  return d;
}

py::dict ShapeDict(const data::WindowShape& s) {
  py::dict d;
  d["k"] = s.k, d["l"] = s.l, d["image_size"] = s.image_size, d["grid_size"] = s.grid_size;
  d["inputs"] = s.inputs, d["input_dim"] = s.input_dim();
  return d;
}

// registers Python callables as policy families for one study and removes them afterwards, also
// when the study throws
class RegisteredCallables {
 public:
  explicit RegisteredCallables(const py::dict& extra) {
    for (const auto& [k, v] : extra) {
      const std::string name = py::str(k);
      py::object fn = py::reinterpret_borrow<py::object>(v);
      if (!py::hasattr(fn, "__call__"))
        throw py::value_error(fmt::format("policy '{}' is not callable", name));
      eval::PolicyFamily f;
      f.name = name;
      f.factory = [name, fn](const eval::ProjectConfig&,
                             const std::string&) -> std::unique_ptr<policy::Policy> {
        py::gil_scoped_acquire gil;
        return std::make_unique<CallablePolicy>(name, fn);
      };
      eval::RegisterPolicyFamily(std::move(f));
      names_.push_back(name);
    }
  }
  ~RegisteredCallables() {
    for (const auto& n : names_) eval::UnregisterPolicyFamily(n);
  }
  const std::vector<std::string>& names() const { return names_; }

 private:
  std::vector<std::string> names_;
};

// ---- the C++ step loop, for the overhead benchmark ----

py::dict BenchWorldSteps(eval::Env& env, int steps, double v, double w) {
  using Clock = std::chrono::steady_clock;
  sim::World& world = env.world();
  const auto t0 = Clock::now();
  for (int i = 0; i < steps; ++i) world.Step({v, w});
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  py::dict d;
  d["steps"] = steps;
  d["seconds"] = s;
  return d;
}

// ---- the module's parts, registered in this order by PYBIND11_MODULE ----

// the project configuration: Config, load_config and study_gestures
void BindConfig(py::module_& m) {
  py::class_<Config>(m, "Config")
      .def_property_readonly("yaml", [](const Config& c) { return ToYaml(c.cfg); })
      .def_property_readonly("files", [](const Config& c) { return c.files; })
      .def_property_readonly("overrides", [](const Config& c) { return c.overrides; })
      .def_property_readonly("image_size", [](const Config& c) { return c.cfg.sim.camera.resolution; })
      .def_property_readonly("camera_enabled", [](const Config& c) { return c.cfg.sim.camera.enabled; })
      .def_property_readonly("grid_size", [](const Config& c) { return c.cfg.sim.occupancy.size; })
      .def_property_readonly("grid_resolution", [](const Config& c) { return c.cfg.sim.occupancy.resolution; })
      .def_property_readonly("dt", [](const Config& c) { return c.cfg.sim.dt(); })
      .def_property_readonly("max_episode_s", [](const Config& c) { return c.cfg.policy.max_episode_s; })
      .def_property_readonly("v_min", [](const Config& c) { return c.cfg.sim.robot.v_min; })
      .def_property_readonly("v_max", [](const Config& c) { return c.cfg.sim.robot.v_max; })
      .def_property_readonly("w_max", [](const Config& c) { return c.cfg.sim.robot.w_max; })
      .def_property_readonly("room", [](const Config& c) {
        const sim::SceneLayout l = sim::MakeLayout(c.cfg.sim.room);
        return std::vector<double>{l.x_min, l.y_min, l.x_max, l.y_max};
      })
      .def_property_readonly("eval_participants", [](const Config& c) { return c.cfg.study.participants; })
      .def_property_readonly("train_participants", [](const Config& c) { return c.cfg.collect.participants; });
  m.def("load_config", &LoadProject, py::arg("files"), py::arg("overrides"));
  m.def("study_gestures", [] { return StudyGestureNames(); });
}

// the environment: Env
void BindEnv(py::module_& m) {
  py::class_<eval::Env>(m, "Env")
      .def(py::init([](const Config& c, const std::string& action, double collision_penalty,
                       double intrusion_penalty, double goal_bonus, bool stop_on_collision) {
             eval::EnvOptions o;
             o.action = eval::ParseActionMode(action);
             o.collision_penalty = collision_penalty;
             o.intrusion_penalty = intrusion_penalty;
             o.goal_bonus = goal_bonus;
             o.stop_on_collision = stop_on_collision;
             return std::make_unique<eval::Env>(c.cfg, o);
           }),
           py::arg("config"), py::arg("action"), py::arg("collision_penalty"),
           py::arg("intrusion_penalty"), py::arg("goal_bonus"), py::arg("stop_on_collision"))
      .def("reset",
           [](eval::Env& e, const std::string& gesture, int participant, const std::string& pool,
              uint64_t seed) {
             e.Reset(ParseGesture(gesture), participant, sim::ParsePool(pool), seed);
             return ObsToDict(e.observation());
           },
           py::arg("gesture"), py::arg("participant"), py::arg("pool"), py::arg("seed"))
      .def("step",
           [](eval::Env& e, const py::handle& action) {
             const auto a = Pair(action, "action");
             const eval::EnvStep s = e.Step(a[0], a[1]);
             return py::make_tuple(ObsToDict(e.observation()), s.reward, s.terminated, s.truncated);
           })
      .def("info", [](const eval::Env& e) {
        py::dict d = InfoToDict(e.info());
        const sim::Scenario& sc = e.scenario();
        d["seed"] = e.seed();
        d["participant"] = sc.participant_id;
        d["pool"] = std::string(sim::PoolName(sc.pool));
        d["start"] = Vec({sc.start.x, sc.start.y, sc.start.theta});
        d["steps"] = e.steps();
        if (e.options().action == eval::ActionMode::kWaypoint && e.steps() > 0)
          d["mpc"] = RecordToDict(e.waypoint_record());
        return d;
      })
      .def("result", [](const eval::Env& e) { return Json(e.Result()); })
      .def("trajectory", &Trajectory)
      .def("render", [](const eval::Env& e, const std::string& title) { return ImageArray(e.Render(title)); },
           py::arg("title") = "")
      .def_property_readonly("done", &eval::Env::done)
      .def_property_readonly("started", &eval::Env::started)
      .def("bench_world_steps", &BenchWorldSteps, py::arg("steps"), py::arg("v"), py::arg("w"));
}

// the policies: Policy, make_policy, make_expert and the checkpoint helpers
void BindPolicies(py::module_& m) {
  py::class_<PyPolicy>(m, "Policy")
      .def_property_readonly("name", [](const PyPolicy& p) { return p.p->name(); })
      .def("reset", &PyPolicy::Reset, py::arg("goal"), py::arg("seed") = 0)
      .def("act", &PyPolicy::Act, py::arg("obs"))
      .def("record", [](const PyPolicy& p) { return RecordToDict(p.p->record()); });
  m.def("make_policy",
        [](const Config& c, const std::string& family, const std::string& checkpoint) {
          auto out = std::make_unique<PyPolicy>();
          out->p = eval::MakePolicy(c.cfg, family, checkpoint);
          out->sim = c.cfg.sim;
          return out;
        },
        py::arg("config"), py::arg("family"), py::arg("checkpoint") = "");
  m.def("make_expert",
        [](eval::Env& env) {
          auto out = std::make_unique<PyPolicy>();
          out->p = eval::MakePolicy(env.config(), "expert");
          out->sim = env.config().sim;
          out->env = &env;
          return out;
        },
        py::arg("env"), py::keep_alive<0, 1>());
  m.def("tune_malloc", [] { model::TuneMalloc(model::MallocMode::kHeapOnly); });
  m.def("is_torchscript_model", &model::IsTorchScriptModel, py::arg("path"));
  // an untrained, seeded C++ checkpoint (tests and examples of the weights' round trip)
  m.def("write_random_checkpoint",
        [](const std::string& path, const std::string& net_json, uint64_t seed) {
          model::WriteRandomCheckpoint(path, ParseConfigString<model::NetConfig>(net_json, "net"),
                                       seed);
        },
        py::arg("path"), py::arg("net_json") = "{}", py::arg("seed") = 0);
}

// the judge and the study: judge and study
void BindStudy(py::module_& m) {
  m.def("judge", &JudgeTrajectory, py::arg("trajectory"), py::arg("config"));

  m.def("study",
        [](const Config& c, const std::vector<std::string>& builtin, const py::dict& extra,
           const std::string& models_dir, const std::string& out_dir, bool progress) {
          const RegisteredCallables registered(extra);
          eval::StudyRequest req;
          req.models_dir = models_dir;
          req.out_dir = out_dir;
          req.policies = builtin;
          req.policies.insert(req.policies.end(), registered.names().begin(),
                              registered.names().end());
          req.progress = progress;
          req.config_yaml = ToYaml(c.cfg);
          eval::StudyOutcome outcome;
          {
            py::gil_scoped_release release;
            outcome = eval::RunStudy(c.cfg, req);
          }
          py::dict d;
          d["trials"] = outcome.trials;
          d["run_now"] = outcome.run_now;
          d["resumed"] = outcome.resumed;
          d["seconds"] = outcome.seconds;
          d["summary"] = Json(outcome.summary);
          d["headline"] = outcome.headline;
          return d;
        },
        py::arg("config"), py::arg("builtin"), py::arg("extra"), py::arg("models_dir"),
        py::arg("out_dir"), py::arg("progress"));
}

// the dataset: Windows
void BindDataset(py::module_& m) {
  py::class_<data::Hdf5Windows>(m, "Windows")
      .def(py::init([](const std::vector<std::string>& files, const std::string& split,
                       const std::vector<std::string>& gestures, int k, int l, bool pad_end,
                       const std::vector<std::string>& inputs) {
             data::WindowOptions o;
             o.split = split;
             o.gestures = gestures;
             o.k = k;
             o.l = l;
             o.pad_end = pad_end;
             o.inputs = inputs;
             return data::Hdf5Windows::Open(files, o);
           }),
           py::arg("files"), py::arg("split"), py::arg("gestures"), py::arg("k"), py::arg("l"),
           py::arg("pad_end"), py::arg("inputs") = std::vector<std::string>{})
      .def("__len__", &data::Hdf5Windows::size)
      .def("get",
           [](const data::Hdf5Windows& w, int64_t i) {
             if (i < 0) i += w.size();
             if (i < 0 || i >= w.size())
               throw py::index_error(fmt::format("window {} outside [0, {})", i, w.size()));
             data::Window win;
             {
               py::gil_scoped_release release;
               w.Get(i, &win);
             }
             return WindowToDict(win, w.shape());
           })
      .def("get_batch", &WindowBatch, py::arg("indices"), py::arg("threads") = 2)
      .def("locate",
           [](const data::Hdf5Windows& w, int64_t i) {
             const auto [d, n] = w.Locate(i);
             return py::make_tuple(w.demos()[size_t(d)].name, n);
           })
      .def("demo_of", &data::Hdf5Windows::DemoOf)
      .def("gesture_of", &data::Hdf5Windows::GestureOf)
      .def_property_readonly("shape", [](const data::Hdf5Windows& w) { return ShapeDict(w.shape()); })
      .def_property_readonly("demos", [](const data::Hdf5Windows& w) {
        std::vector<std::string> names;
        for (const auto& d : w.demos()) names.push_back(d.name);
        return names;
      });
}

// the arguments of Predictor.predict / predict_answers from Python arrays, checked
struct PredictArgs {
  std::vector<const uint8_t*> frames;
  std::vector<const int8_t*> grids;
  std::vector<float> in_values;
  std::vector<const float*> in_ptrs;
  std::array<float, 2> tau{};
  py::array_t<uint8_t, py::array::c_style | py::array::forcecast> rgb;  // what frames point into
  py::array_t<int8_t, py::array::c_style | py::array::forcecast> grid;
  const float* const* inputs() const { return in_values.empty() ? nullptr : in_ptrs.data(); }
};

PredictArgs ReadPredictArgs(const policy::DeltaPredictor& p, const py::handle& rgb_h,
                            const py::handle& grid_h, const py::handle& tau_h,
                            const py::object& inputs_h) {
  const auto s = p.shape();
  PredictArgs a;
  a.rgb = Input<uint8_t>(rgb_h, "rgb");
  a.grid = Input<int8_t>(grid_h, "occupancy");
  const auto tau = Pair(tau_h, "tau");
  a.tau = {float(tau[0]), float(tau[1])};
  if (a.rgb.size() != py::ssize_t(s.k) * s.image_size * s.image_size * 3)
    throw py::value_error(fmt::format("rgb must be ({}, {}, {}, 3) uint8", s.k, s.image_size, s.image_size));
  if (a.grid.size() != py::ssize_t(s.k) * s.grid_size * s.grid_size)
    throw py::value_error(fmt::format("occupancy must be ({}, {}, {}) int8", s.k, s.grid_size, s.grid_size));
  for (int t = 0; t < s.k; ++t) {
    a.frames.push_back(a.rgb.data() + size_t(t) * s.image_size * s.image_size * 3);
    a.grids.push_back(a.grid.data() + size_t(t) * s.grid_size * s.grid_size);
  }
  // the input channels (k, input_dim) float32, when the network reads some
  const size_t D = size_t(s.input_dim());
  if (D == 0) return a;
  if (inputs_h.is_none())
    throw py::value_error(fmt::format("the network reads the channels [{}]: pass inputs ({}, {}) "
                                      "float32", fmt::join(s.inputs, ", "), s.k, D));
  auto in = Input<float>(inputs_h, "inputs");
  a.in_values.resize(size_t(s.k) * D);
  if (size_t(in.size()) != a.in_values.size())
    throw py::value_error(fmt::format("inputs must be ({}, {}) float32", s.k, D));
  std::memcpy(a.in_values.data(), in.data(), a.in_values.size() * sizeof(float));
  for (int t = 0; t < s.k; ++t) a.in_ptrs.push_back(a.in_values.data() + size_t(t) * D);
  return a;
}

// a C++ network (checkpoint or TorchScript) from Python: Predictor
void BindPredictor(py::module_& m) {
  py::class_<policy::DeltaPredictor>(m, "Predictor")
      .def(py::init([](const std::string& path, int threads) {
             return policy::LoadDeltaPredictor(path, threads);
           }),
           py::arg("path"), py::arg("threads") = 1)
      .def_property_readonly("shape", [](const policy::DeltaPredictor& p) { return ShapeDict(p.shape()); })
      .def_property_readonly("answer_classes", &policy::DeltaPredictor::answer_classes)
      .def("predict", [](policy::DeltaPredictor& p, const py::handle& rgb_h, const py::handle& grid_h,
                         const py::handle& tau_h, const py::object& inputs_h) {
        const PredictArgs a = ReadPredictArgs(p, rgb_h, grid_h, tau_h, inputs_h);
        const int l = p.shape().l;
        std::vector<float> out(size_t(l) * 2);
        p.Predict(a.frames.data(), a.grids.data(), a.tau, out.data(), a.inputs());
        return Array<float>({l, 2}, out.data());
      }, py::arg("rgb"), py::arg("occupancy"), py::arg("tau"), py::arg("inputs") = py::none())
      .def("predict_answers", [](policy::DeltaPredictor& p, const py::handle& rgb_h,
                                 const py::handle& grid_h, const py::handle& tau_h,
                                 const py::object& inputs_h) {
        const PredictArgs a = ReadPredictArgs(p, rgb_h, grid_h, tau_h, inputs_h);
        const int l = p.shape().l, c = p.answer_classes();
        std::vector<float> answers(size_t(std::max(c, 1)) * size_t(l) * 2),
            logits(size_t(std::max(c, 1)));
        p.PredictAnswers(a.frames.data(), a.grids.data(), a.tau, answers.data(), logits.data(),
                         a.inputs());
        return py::make_tuple(Array<float>({c, l, 2}, answers.data()),
                              Array<float>({c}, logits.data()));
      }, py::arg("rgb"), py::arg("occupancy"), py::arg("tau"), py::arg("inputs") = py::none());
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "gesture2path C++ core (see the gesture2path package for the Python API)";
  // g2p::Error -> gesture2path.Error (a RuntimeError) with the C++ message
  py::register_exception<g2p::Error>(m, "Error", PyExc_RuntimeError);
  BindConfig(m);
  BindEnv(m);
  BindPolicies(m);
  BindStudy(m);
  BindDataset(m);
  BindPredictor(m);
}
