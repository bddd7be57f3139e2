#include "g2p/eval/trace.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>

#include "g2p/core/encode.h"
#include "g2p/core/fileio.h"
#include "g2p/core/error.h"
#include "g2p/core/mcap.h"
#include "g2p/sim/figures.h"
#include "g2p/sim/lidar.h"
#include "replay_html.h"

namespace g2p::eval {
namespace {
using nlohmann::ordered_json;

// the skeleton's bones as keypoint pairs (top-down and in 3D)
constexpr std::array<std::array<int, 2>, 14> kBones = {{
    {sim::kPelvis, sim::kNeck}, {sim::kNeck, sim::kHead},
    {sim::kNeck, sim::kLeftShoulder}, {sim::kLeftShoulder, sim::kLeftElbow},
    {sim::kLeftElbow, sim::kLeftHand}, {sim::kNeck, sim::kRightShoulder},
    {sim::kRightShoulder, sim::kRightElbow}, {sim::kRightElbow, sim::kRightHand},
    {sim::kPelvis, sim::kLeftHip}, {sim::kLeftHip, sim::kLeftKnee},
    {sim::kLeftKnee, sim::kLeftFoot}, {sim::kPelvis, sim::kRightHip},
    {sim::kRightHip, sim::kRightKnee}, {sim::kRightKnee, sim::kRightFoot},
}};

// a value rounded to `decimals` (mm for positions): compact JSON without visible loss
double Round(double v, int decimals = 3) {
  const double s = std::pow(10.0, decimals);
  return std::isfinite(v) ? std::round(v * s) / s : 0.0;
}

std::string StatusOf(const policy::StepRecord* r) {
  if (!r) return "command";
  if (r->fallback) return "fallback: " + (r->reason.empty() ? std::string("plain MPC") : r->reason);
  if (r->predicted) return "network";
  return r->predicted_path_W.empty() ? "mpc" : "tracking";
}

}  // namespace

EpisodeTrace::EpisodeTrace(const sim::World& world, TraceOptions options)
    : layout(world.layout()), robot(world.config().robot), camera(world.config().camera),
      options_(options) {
  Require(options.frame_stride >= 0 && options.pose_stride >= 1,
          "trace: frame_stride must be >= 0 and pose_stride >= 1 (got {}, {})",
          options.frame_stride, options.pose_stride);
}

std::function<void(const sim::Observation&, const policy::StepRecord*, const sim::StepInfo&)>
EpisodeTrace::Recorder() {
  return [this](const sim::Observation& obs, const policy::StepRecord* r,
                const sim::StepInfo& truth) { Record(obs, r, truth); };
}

void EpisodeTrace::Record(const sim::Observation& obs, const policy::StepRecord* r,
                          const sim::StepInfo& truth) {
  const size_t n = count_++;
  const std::string status = StatusOf(r);
  if (status != last_status_ && status.starts_with("fallback"))
    events.push_back({obs.t, "fallback", status});
  last_status_ = status;
  // events on the step they happen, kept or not
  const bool collided = truth.collision && !last_collision_;
  last_collision_ = truth.collision;
  if (collided)
    events.push_back({obs.t, "contact",
                      truth.collision_person      ? "contact with the person"
                      : truth.collision_bystander ? "contact with a bystander"
                                                  : "contact with a wall or obstacle"});
  const std::string phase(sim::PhaseName(truth.phase));
  if (n > 0 && phase != last_phase_) events.push_back({obs.t, "phase", phase});
  last_phase_ = phase;
  const bool keep_frame = options_.frame_stride > 0 && n % size_t(options_.frame_stride) == 0;
  if (n % size_t(options_.pose_stride) != 0 && !keep_frame && !collided) return;
  TraceStep s;
  s.t = obs.t;
  s.robot = obs.pose;
  s.person = truth.X_WH;
  s.velocity = obs.velocity;
  s.keypoints = truth.keypoints_W;
  s.status = status;
  s.phase = phase;
  s.person_clearance = truth.person_clearance;
  for (int b = 0; b < truth.num_bystanders; ++b) s.bystanders.push_back(truth.bystanders[size_t(b)].X_WH);
  s.collision = truth.collision;
  if (r) {
    s.command = r->command;
    s.target_W = r->target_W;
    s.planned_W = r->planned_W;
  }
  if (keep_frame && obs.image_size > 0) {
    s.frame = int(frames.size());
    frames.push_back(sim::CameraImage(obs));
    frame_t.push_back(obs.frame_t);
  }
  if (keep_frame && !obs.occupancy.empty()) {
    s.grid = int(grids.size());
    grids.push_back(obs.occupancy);
  }
  steps.push_back(std::move(s));
}

void EpisodeTrace::Finish(const policy::EpisodeLog& log, const judge::Verdict& v,
                          const EpisodeMetrics& metrics) {
  scenario = log.scenario;
  predictions = log.predictions;
  if (log.gesture_onset_t >= 0) {
    events.push_back({log.gesture_onset_t, "onset",
                      fmt::format("gesture onset: {}", GestureName(log.scenario.gesture))});
    if (std::isfinite(metrics.legibility_s))
      events.push_back({log.gesture_onset_t + metrics.legibility_s, "commit",
                        "committed to the answer"});
  }
  if (v.time_to_goal_s >= 0) events.push_back({v.time_to_goal_s, "goal", "goal reached"});
  passed = v.passed;
  verdict = v.passed ? "passed" : v.reason;
  const double end = log.steps.empty() ? 0.0 : log.steps.back().t;
  events.push_back({end, "verdict",
                    fmt::format("{}: {}, collisions {}, min clearance {:.2f} m",
                                v.answered ? "answered" : "not answered", verdict, v.collisions,
                                v.min_person_clearance_m)});
  std::stable_sort(events.begin(), events.end(),
                   [](const TraceEvent& a, const TraceEvent& b) { return a.t < b.t; });
}

// ---------------------------------------------------------------------------------------------
// MCAP in Foxglove's schemas (JSON encoding)

namespace {

ordered_json Time(double t) {
  const uint64_t ns = mcap::Nanoseconds(t);
  return {{"sec", ns / 1000000000ull}, {"nsec", ns % 1000000000ull}};
}
ordered_json Vec3(double x, double y, double z) { return {{"x", x}, {"y", y}, {"z", z}}; }
ordered_json Yaw(double yaw) {
  return {{"x", 0.0}, {"y", 0.0}, {"z", std::sin(yaw / 2)}, {"w", std::cos(yaw / 2)}};
}
ordered_json PoseJson(double x, double y, double z, double yaw) {
  return {{"position", Vec3(x, y, z)}, {"orientation", Yaw(yaw)}};
}
ordered_json Rgba(double r, double g, double b, double a = 1.0) {
  return {{"r", r}, {"g", g}, {"b", b}, {"a", a}};
}

// a minimal JSON Schema naming the fields a message carries (Foxglove picks the panel by the
// schema name; the schema documents the message for other readers)
std::string SchemaOf(const std::string& title, const std::vector<std::string>& fields) {
  ordered_json props = ordered_json::object();
  for (const auto& f : fields) props[f] = ordered_json::object();
  return ordered_json{{"title", title}, {"type", "object"}, {"properties", props}}.dump();
}

ordered_json Entity(double t, const std::string& frame, const std::string& id, bool locked) {
  return {{"timestamp", Time(t)}, {"frame_id", frame}, {"id", id},
          {"lifetime", Time(0)}, {"frame_locked", locked}, {"metadata", ordered_json::array()},
          {"arrows", ordered_json::array()}, {"cubes", ordered_json::array()},
          {"spheres", ordered_json::array()}, {"cylinders", ordered_json::array()},
          {"lines", ordered_json::array()}, {"triangles", ordered_json::array()},
          {"texts", ordered_json::array()}, {"models", ordered_json::array()}};
}

ordered_json Line(int type, double thickness, const ordered_json& points, const ordered_json& color) {
  return {{"type", type}, {"pose", PoseJson(0, 0, 0, 0)}, {"thickness", thickness},
          {"scale_invariant", false}, {"points", points}, {"color", color},
          {"colors", ordered_json::array()}, {"indices", ordered_json::array()}};
}

// the room, the goal and the robot's footprint: sent once, kept (lifetime 0)
ordered_json StaticScene(const EpisodeTrace& tr) {
  ordered_json room = Entity(0, "map", "room", false);
  const auto& L = tr.layout;
  room["lines"].push_back(Line(1, 0.05,
                               {Vec3(L.x_min, L.y_min, 0), Vec3(L.x_max, L.y_min, 0),
                                Vec3(L.x_max, L.y_max, 0), Vec3(L.x_min, L.y_max, 0)},
                               Rgba(0.3, 0.3, 0.3)));
  for (const auto& o : L.obstacles) {
    const ordered_json pose = PoseJson(o.centre.x(), o.centre.y(), o.height / 2, o.yaw);
    if (o.kind == sim::StaticObstacle::Kind::kBox) {
      room["cubes"].push_back({{"pose", pose}, {"size", Vec3(2 * o.half_x, 2 * o.half_y, o.height)},
                               {"color", Rgba(0.55, 0.5, 0.45, 0.9)}});
    } else {
      room["cylinders"].push_back({{"pose", pose},
                                   {"size", Vec3(2 * o.radius, 2 * o.radius, o.height)},
                                   {"bottom_scale", 1.0}, {"top_scale", 1.0},
                                   {"color", Rgba(0.55, 0.5, 0.45, 0.9)}});
    }
  }
  ordered_json goal = Entity(0, "map", "goal", false);
  const double r = tr.scenario.goal_radius;
  goal["cylinders"].push_back({{"pose", PoseJson(tr.scenario.goal.x(), tr.scenario.goal.y(), 0.01, 0)},
                               {"size", Vec3(2 * r, 2 * r, 0.02)}, {"bottom_scale", 1.0},
                               {"top_scale", 1.0}, {"color", Rgba(0.1, 0.7, 0.2, 0.4)}});
  ordered_json base = Entity(0, "base_link", "robot", true);
  base["cubes"].push_back({{"pose", PoseJson(tr.robot.x_offset, 0, tr.robot.base_height / 2, 0)},
                           {"size", Vec3(tr.robot.length, tr.robot.width, tr.robot.base_height)},
                           {"color", Rgba(0.2, 0.35, 0.8, 0.9)}});
  return {{"deletions", ordered_json::array()}, {"entities", {room, goal, base}}};
}

ordered_json PersonScene(const TraceStep& s) {
  ordered_json person = Entity(s.t, "map", "person", false);
  ordered_json pts = ordered_json::array();
  for (const auto& bone : kBones)
    for (int k : bone) {
      const auto& p = s.keypoints[size_t(k)];
      pts.push_back(Vec3(Round(p.x()), Round(p.y()), Round(p.z())));
    }
  person["lines"].push_back(Line(2, 0.05, pts, Rgba(0.85, 0.3, 0.1)));
  if (s.bystanders.empty()) return {{"deletions", ordered_json::array()}, {"entities", {person}}};
  // bystanders: a body-sized cylinder each
  ordered_json others = Entity(s.t, "map", "bystanders", false);
  for (const Pose2& b : s.bystanders)
    others["cylinders"].push_back({{"pose", PoseJson(Round(b.x), Round(b.y), 0.85, Round(b.theta))},
                                   {"size", Vec3(0.5, 0.5, 1.7)},
                                   {"bottom_scale", 1.0},
                                   {"top_scale", 1.0},
                                   {"color", Rgba(0.0, 0.55, 0.55, 0.8)}});
  return {{"deletions", ordered_json::array()}, {"entities", {person, others}}};
}

ordered_json Poses(double t, const std::vector<Eigen::Vector2d>& path) {
  ordered_json poses = ordered_json::array();
  for (size_t i = 0; i < path.size(); ++i) {
    const Eigen::Vector2d d = i + 1 < path.size() ? Eigen::Vector2d(path[i + 1] - path[i])
                              : i > 0             ? Eigen::Vector2d(path[i] - path[i - 1])
                                                  : Eigen::Vector2d(1, 0);
    poses.push_back(PoseJson(Round(path[i].x()), Round(path[i].y()), 0.05, std::atan2(d.y(), d.x())));
  }
  return {{"timestamp", Time(t)}, {"frame_id", "map"}, {"poses", poses}};
}

ordered_json Transforms(const EpisodeTrace& tr, const TraceStep& s) {
  ordered_json base = {{"timestamp", Time(s.t)}, {"parent_frame_id", "map"},
                       {"child_frame_id", "base_link"},
                       {"translation", Vec3(s.robot.x, s.robot.y, 0)}, {"rotation", Yaw(s.robot.theta)}};
  // the head camera: forward, up, pitched by tilt_deg (negative looks down)
  const double pitch = -tr.camera.tilt_deg * std::numbers::pi / 180.0;
  ordered_json cam = {{"timestamp", Time(s.t)}, {"parent_frame_id", "base_link"},
                      {"child_frame_id", "camera"},
                      {"translation", Vec3(tr.camera.forward, 0, tr.camera.height)},
                      {"rotation", {{"x", 0.0}, {"y", std::sin(pitch / 2)}, {"z", 0.0},
                                    {"w", std::cos(pitch / 2)}}}};
  return {{"transforms", {base, cam}}};
}

ordered_json GridMessage(const grid::OccupancyGrid& g, double t) {
  // the cells as ROS has them (int8: 0 free, 100 occupied, -1 unknown), row-major from the
  // origin corner; the origin is given in base_link
  const auto cells = g.data();
  const Pose2& o = g.origin();
  return {{"timestamp", Time(t)}, {"frame_id", "base_link"},
          {"pose", PoseJson(o.x, o.y, 0.005, o.theta)},
          {"column_count", g.width()}, {"cell_size", {{"x", g.resolution()}, {"y", g.resolution()}}},
          {"row_stride", g.width()}, {"cell_stride", 1},
          {"fields", {{{"name", "occupancy"}, {"offset", 0}, {"type", 2}}}},  // INT8
          {"data", Base64(std::string_view(reinterpret_cast<const char*>(cells.data()), cells.size()))}};
}

ordered_json StatusMessage(const EpisodeTrace& tr, const TraceStep& s) {
  return {{"timestamp", Time(s.t)}, {"policy", tr.info.value("policy", "")},
          {"status", s.status}, {"phase", s.phase},
          {"v", Round(s.velocity.v)}, {"w", Round(s.velocity.w)},
          {"command_v", Round(s.command.v)}, {"command_w", Round(s.command.w)},
          {"target", {Round(s.target_W.x()), Round(s.target_W.y())}},
          {"person_clearance_m", Round(s.person_clearance)}, {"collision", s.collision}};
}

}  // namespace

void WriteMcap(const EpisodeTrace& tr, const std::string& path) {
  mcap::Writer w;
  auto channel = [&](const std::string& schema, const std::string& topic,
                     const std::vector<std::string>& fields) {
    return w.AddChannel(w.AddSchema(schema, "jsonschema", SchemaOf(schema, fields)), topic, "json");
  };
  const uint16_t image = channel("foxglove.CompressedImage", "/camera/image",
                                 {"timestamp", "frame_id", "data", "format"});
  const uint16_t grid = channel("foxglove.Grid", "/occupancy",
                                {"timestamp", "frame_id", "pose", "column_count", "cell_size",
                                 "row_stride", "cell_stride", "fields", "data"});
  const uint16_t scene = channel("foxglove.SceneUpdate", "/scene", {"deletions", "entities"});
  const uint16_t poses_schema = w.AddSchema("foxglove.PosesInFrame", "jsonschema",
                                            SchemaOf("foxglove.PosesInFrame",
                                                     {"timestamp", "frame_id", "poses"}));
  const uint16_t pred = w.AddChannel(poses_schema, "/prediction", "json");
  const uint16_t plan = w.AddChannel(poses_schema, "/mpc/plan", "json");
  const uint16_t tf = channel("foxglove.FrameTransforms", "/tf", {"transforms"});
  const uint16_t status = channel("gesture2path.Status", "/status",
                                  {"timestamp", "policy", "status", "phase", "v", "w", "command_v",
                                   "command_w", "target", "person_clearance_m", "collision"});
  const uint16_t events = channel("foxglove.Log", "/events",
                                  {"timestamp", "level", "message", "name", "file", "line"});
  w.Write(scene, 0, StaticScene(tr).dump());
  for (const TraceStep& s : tr.steps) {
    const uint64_t ns = mcap::Nanoseconds(s.t);
    w.Write(tf, ns, Transforms(tr, s).dump());
    w.Write(scene, ns, PersonScene(s).dump());
    w.Write(status, ns, StatusMessage(tr, s).dump());
    if (!s.planned_W.empty()) w.Write(plan, ns, Poses(s.t, s.planned_W).dump());
    if (s.frame >= 0) {
      ordered_json m = {{"timestamp", Time(tr.frame_t[size_t(s.frame)])}, {"frame_id", "camera"},
                        {"data", Base64(EncodePng(tr.frames[size_t(s.frame)]))}, {"format", "png"}};
      w.Write(image, ns, m.dump());
    }
    if (s.grid >= 0) w.Write(grid, ns, GridMessage(tr.grids[size_t(s.grid)], s.t).dump());
  }
  for (const auto& p : tr.predictions)
    w.Write(pred, mcap::Nanoseconds(p.t), Poses(p.t, p.path_W).dump());
  for (const TraceEvent& e : tr.events) {
    const int level = e.kind == "contact" ? 4 : e.kind == "fallback" ? 3 : 2;
    ordered_json m = {{"timestamp", Time(e.t)}, {"level", level}, {"message", e.text},
                      {"name", e.kind}, {"file", ""}, {"line", 0}};
    w.Write(events, mcap::Nanoseconds(e.t), m.dump());
  }
  w.Save(path);
}

// ---------------------------------------------------------------------------------------------
// the replay viewer's JSON

namespace {

ordered_json Flat(const std::vector<Eigen::Vector2d>& pts, size_t stride = 1) {
  ordered_json a = ordered_json::array();
  for (size_t i = 0; i < pts.size(); i += stride) {
    a.push_back(Round(pts[i].x(), 2));
    a.push_back(Round(pts[i].y(), 2));
  }
  return a;
}

ordered_json LayoutJson(const sim::SceneLayout& L) {
  ordered_json obs = ordered_json::array();
  for (const auto& o : L.obstacles) {
    if (o.kind == sim::StaticObstacle::Kind::kBox)
      obs.push_back({{"box", {Round(o.centre.x()), Round(o.centre.y()), Round(o.half_x),
                              Round(o.half_y), Round(o.yaw)}}});
    else
      obs.push_back({{"circle", {Round(o.centre.x()), Round(o.centre.y()), Round(o.radius)}}});
  }
  return {{"bounds", {L.x_min, L.x_max, L.y_min, L.y_max}}, {"obstacles", obs}};
}

}  // namespace

nlohmann::ordered_json ReplayJson(const EpisodeTrace& tr) {
  ordered_json j = tr.info;
  j["title"] = tr.title;
  j["passed"] = tr.passed;
  j["verdict"] = tr.verdict;
  j["room"] = LayoutJson(tr.layout);
  j["robot"] = {{"length", tr.robot.length}, {"width", tr.robot.width},
                {"x_offset", tr.robot.x_offset}};
  j["goal"] = {Round(tr.scenario.goal.x()), Round(tr.scenario.goal.y()), tr.scenario.goal_radius};
  ordered_json t = ordered_json::array(), robot = ordered_json::array(),
               person = ordered_json::array(), skeleton = ordered_json::array(),
               target = ordered_json::array(), plan = ordered_json::array(),
               status = ordered_json::array(), frame = ordered_json::array(),
               grid = ordered_json::array();
  for (const TraceStep& s : tr.steps) {
    t.push_back(Round(s.t, 2));
    for (double v : {s.robot.x, s.robot.y, s.robot.theta}) robot.push_back(Round(v));
    for (double v : {s.person.x, s.person.y, s.person.theta}) person.push_back(Round(v));
    ordered_json sk = ordered_json::array();
    for (const auto& p : s.keypoints) {  // top-down: x, y
      sk.push_back(Round(p.x(), 2));
      sk.push_back(Round(p.y(), 2));
    }
    skeleton.push_back(sk);
    target.push_back(Round(s.target_W.x(), 2));
    target.push_back(Round(s.target_W.y(), 2));
    plan.push_back(Flat(s.planned_W, 2));
    status.push_back(s.status + " | " + s.phase);
    frame.push_back(s.frame);
    grid.push_back(s.grid);
  }
  j["t"] = t;
  j["pose"] = robot;
  j["person"] = person;
  j["skeleton"] = skeleton;
  j["bones"] = kBones;
  j["target"] = target;
  j["plan"] = plan;
  j["status"] = status;
  j["frame"] = frame;
  j["grid"] = grid;
  if (!tr.steps.empty() && !tr.steps.front().bystanders.empty()) {
    // per step: x, y, yaw of each bystander (only with bystanders)
    ordered_json by = ordered_json::array();
    for (const TraceStep& s : tr.steps) {
      ordered_json at = ordered_json::array();
      for (const Pose2& b : s.bystanders)
        for (double v : {b.x, b.y, b.theta}) at.push_back(Round(v));
      by.push_back(at);
    }
    j["bystanders"] = by;
  }
  ordered_json preds = ordered_json::array();
  for (const auto& p : tr.predictions) preds.push_back({{"t", Round(p.t, 2)}, {"path", Flat(p.path_W)}});
  j["predictions"] = preds;
  ordered_json frames = ordered_json::array(), grids = ordered_json::array();
  for (const Image& f : tr.frames) frames.push_back(Base64(EncodePng(f)));
  for (const auto& g : tr.grids) grids.push_back(Base64(EncodePng(sim::OccupancyImage(g))));
  j["frames"] = frames;
  j["grids"] = grids;
  ordered_json events = ordered_json::array();
  for (const auto& e : tr.events) events.push_back({{"t", Round(e.t, 2)}, {"kind", e.kind}, {"text", e.text}});
  j["events"] = events;
  return j;
}

void WriteReplayHtml(const std::string& path, const std::vector<nlohmann::ordered_json>& trials,
                     const std::string& title) {
  ordered_json data = {{"title", title}, {"trials", trials}};
  std::string json = data.dump();
  // inside <script> a "</" could close the tag: JSON allows "<\/" for it
  std::string safe;
  safe.reserve(json.size());
  for (size_t i = 0; i < json.size(); ++i) {
    if (json[i] == '<' && i + 1 < json.size() && json[i + 1] == '/') {
      safe += "<\\/";
      ++i;
    } else {
      safe += json[i];
    }
  }
  std::string html(kReplayHtml);
  const std::string marker = "/*G2P_REPLAY_DATA*/";
  const size_t at = html.find(marker);
  Require(at != std::string::npos, "replay viewer template has no data marker (a broken build?)");
  html.replace(at, marker.size(), safe);
  WriteFileAtomic(path, html);
}

size_t WriteReplayFromFolder(const std::string& replay_dir, const std::string& html_path,
                             const std::string& title) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(replay_dir)) return 0;
  std::vector<std::pair<int64_t, ordered_json>> trials;
  for (const auto& e : fs::directory_iterator(replay_dir)) {
    if (e.path().extension() != ".json") continue;
    const std::string path = e.path().string();
    ordered_json j;
    try {
      j = ordered_json::parse(ReadFile(path));
    } catch (const nlohmann::json::exception& ex) {
      Fail("replay trial '{}' is not JSON: {}", path, ex.what());
    }
    Require(j.is_object() && j.contains("index") && j.contains("t") && j.contains("pose"),
            "'{}' is not a replay trial (no index, t or pose)", path);
    trials.emplace_back(j["index"].get<int64_t>(), std::move(j));
  }
  if (trials.empty()) return 0;
  std::sort(trials.begin(), trials.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<ordered_json> list;
  for (auto& [index, j] : trials) list.push_back(std::move(j));
  WriteReplayHtml(html_path, list, fmt::format("{} ({} trials)", title, list.size()));
  return fs::file_size(html_path);
}

}  // namespace g2p::eval
