#include <cmath>
#include <utility>
#include <numbers>

#include "g2p/core/error.h"
#include "g2p/core/rng.h"
#include "g2p/sim/world.h"
#include "geometry.h"

namespace g2p::sim {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

double Draw(Rng& rng, const std::array<double, 2>& r) {
  return r[0] == r[1] ? r[0] : rng.Uniform(r[0], r[1]);
}

bool Finite(const Eigen::Vector2d& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

void RequireOnFloor(const SceneLayout& L, const Eigen::Vector2d& p, const char* what) {
  Require(p.x() >= L.x_min && p.x() <= L.x_max && p.y() >= L.y_min && p.y() <= L.y_max,
          "scenario.{} ({:.2f}, {:.2f}) is outside the room's floor [{:.2f}, {:.2f}] x "
          "[{:.2f}, {:.2f}]",
          what, p.x(), p.y(), L.x_min, L.x_max, L.y_min, L.y_max);
}

constexpr std::pair<BystanderKind, std::string_view> kBystanderKinds[] = {
    {BystanderKind::kWalker, "walker"},
    {BystanderKind::kStanding, "standing"},
    {BystanderKind::kPair, "pair"},
    {BystanderKind::kGestureAway, "gesture_away"},
};

// The bystanders of one scenario: placed one by one, each clear of the walls and obstacles, the
// gesturing person, the robot's start and goal and the bystanders placed before it; standing
// people also keep off the robot's route (start -> goal).
class BystanderPlacer {
 public:
  BystanderPlacer(const BystanderConfig& cfg, const ParticipantPools& pools, const SceneLayout& L,
                  const Scenario& sc, uint64_t seed)
      : cfg_(cfg), pools_(pools), L_(L), sc_(sc),
        rng_(Rng::Stream(seed + cfg.seed, "sim.bystanders")) {}

  std::vector<Bystander> Place() {
    std::vector<Bystander> out;
    for (size_t k = 0; int(out.size()) < cfg_.count; ++k) {
      BystanderKind kind = ParseBystanderKind(cfg_.kinds[k % cfg_.kinds.size()]);
      if (kind == BystanderKind::kPair && int(out.size()) + 2 > cfg_.count)
        kind = BystanderKind::kStanding;  // the last place left: one of the pair
      switch (kind) {
        case BystanderKind::kWalker: out.push_back(Walker(out)); break;
        case BystanderKind::kPair: Pair(&out); break;
        default: out.push_back(Standing(kind, out)); break;
      }
    }
    return out;
  }

 private:
  ParticipantStyle Looks() {
    const Pool pool = ParsePool(cfg_.pool);
    // ids far above any study's participants: nobody in the study looks like a bystander
    const int id = 1000000 + int(rng_.UniformInt(0, 8999999));
    return DrawParticipant(id, pool, pools_.Of(pool));
  }
  double RouteDistance(const Eigen::Vector2d& p) const {
    return geom2::PointSegment(p, sc_.start.translation(), sc_.goal);
  }
  // clear of the walls, the person, the robot's start and goal and the others
  bool Clear(const Eigen::Vector2d& p, const std::vector<Bystander>& others) const {
    if (p.x() < L_.x_min + 0.5 || p.x() > L_.x_max - 0.5 || p.y() < L_.y_min + 0.5 ||
        p.y() > L_.y_max - 0.5 || PointClearance(L_, p) < 0.5)
      return false;
    if ((p - sc_.person.translation()).norm() < cfg_.person_clearance_m) return false;
    if ((p - sc_.start.translation()).norm() < 1.5 || (p - sc_.goal).norm() < 1.2) return false;
    for (const Bystander& o : others)
      if ((p - o.pose.translation()).norm() < 1.0) return false;
    return true;
  }
  [[noreturn]] void Unplaceable(const char* what) const {
    Fail("scenario.bystanders: found no place for a {} in the room after 500 tries (count {}; "
         "lower count, route_clearance_m or person_clearance_m, or use a bigger room)",
         what, cfg_.count);
  }
  // a point anywhere on the floor that is clear and `route` m off the route
  Eigen::Vector2d StandingPlace(const std::vector<Bystander>& others, double route,
                                const char* what) {
    for (int tries = 0; tries < 500; ++tries) {
      const Eigen::Vector2d p(rng_.Uniform(L_.x_min, L_.x_max), rng_.Uniform(L_.y_min, L_.y_max));
      if (Clear(p, others) && RouteDistance(p) >= route) return p;
    }
    Unplaceable(what);
  }

  Bystander Walker(const std::vector<Bystander>& others) {
    const double x0 = std::min(sc_.start.x, sc_.goal.x()) + 1.2;
    const double x1 = std::max(sc_.start.x, sc_.goal.x()) - 1.2;
    const double m = cfg_.wall_margin_m;
    for (int tries = 0; tries < 500; ++tries) {
      // a crossing of the route somewhere the robot drives, not through the person
      const double xc = rng_.Uniform(x0, x1);
      if (std::abs(xc - sc_.person.x) < cfg_.person_clearance_m) continue;
      Eigen::Vector2d a(xc + rng_.Uniform(-1, 1), L_.y_min + m);
      Eigen::Vector2d b(xc + rng_.Uniform(-1, 1), L_.y_max - m);
      if (rng_.Bernoulli(0.5)) std::swap(a, b);
      const Eigen::Vector2d p = a + rng_.Uniform(0.05, 0.45) * (b - a);
      const double speed = rng_.Uniform(cfg_.walk_speed[0], cfg_.walk_speed[1]);
      if (PointClearance(L_, a) < 0.4 || PointClearance(L_, b) < 0.4 || !Clear(p, others))
        continue;
      Bystander w;
      w.kind = BystanderKind::kWalker;
      w.style = Looks();
      w.style.walk_speed = speed;
      w.pose = Pose2(p, std::atan2(b.y() - a.y(), b.x() - a.x()));
      w.a = a;
      w.b = b;
      w.speed = speed;
      return w;
    }
    Unplaceable("walker");
  }

  Bystander Standing(BystanderKind kind, const std::vector<Bystander>& others) {
    Bystander s;
    s.kind = kind;
    const Eigen::Vector2d p = StandingPlace(others, cfg_.route_clearance_m, "standing person");
    s.style = Looks();
    if (kind == BystanderKind::kGestureAway) {
      // turned away from the robot's start (its back to where the robot comes from)
      const Eigen::Vector2d away = p - sc_.start.translation();
      s.pose = Pose2(p, WrapAngle(std::atan2(away.y(), away.x()) + rng_.Uniform(-0.5, 0.5)));
      constexpr Gesture kGestures[] = {Gesture::kCircle, Gesture::kLeft, Gesture::kRight};
      s.gesture = kGestures[rng_.UniformInt(0, 2)];
      s.first_onset_s = rng_.Uniform(1.5, 5.0);
      s.period_s = cfg_.gesture_period_s;
    } else {
      s.pose = Pose2(p, rng_.Uniform(-std::numbers::pi, std::numbers::pi));
    }
    return s;
  }

  void Pair(std::vector<Bystander>* out) {
    const double half = 0.5 * cfg_.pair_distance_m;
    for (int tries = 0; tries < 500; ++tries) {
      const Eigen::Vector2d c =
          StandingPlace(*out, cfg_.route_clearance_m + half, "pair of people");
      const double yaw = rng_.Uniform(-std::numbers::pi, std::numbers::pi);
      const Eigen::Vector2d u(std::cos(yaw), std::sin(yaw));
      const Eigen::Vector2d p0 = c - half * u, p1 = c + half * u;
      if (!Clear(p0, *out) || !Clear(p1, *out)) continue;
      Bystander s0, s1;
      s0.kind = s1.kind = BystanderKind::kPair;
      s0.style = Looks();
      s1.style = Looks();
      s0.pose = Pose2(p0, yaw);  // facing each other
      s1.pose = Pose2(p1, WrapAngle(yaw + std::numbers::pi));
      out->push_back(s0);
      out->push_back(s1);
      return;
    }
    Unplaceable("pair of people");
  }

  const BystanderConfig& cfg_;
  const ParticipantPools& pools_;
  const SceneLayout& L_;
  const Scenario& sc_;
  Rng rng_;
};

}  // namespace

std::string_view BystanderKindName(BystanderKind k) {
  for (const auto& [kind, name] : kBystanderKinds)
    if (kind == k) return name;
  return "?";
}

BystanderKind ParseBystanderKind(std::string_view name) {
  for (const auto& [kind, n] : kBystanderKinds)
    if (n == name) return kind;
  Fail("unknown bystander kind '{}' (known: walker, standing, pair, gesture_away)", name);
}

Scenario MakeScenario(const ScenarioConfig& cfg, const RoomConfig& room, Gesture gesture,
                      int participant_id, Pool pool, uint64_t seed) {
  cfg.Validate();
  room.Validate();
  Rng rng = Rng::Stream(seed, "sim.scenario");
  Scenario sc;
  sc.room = room;
  sc.gesture = gesture;
  sc.participant_id = participant_id;
  sc.pool = pool;
  sc.style = DrawParticipant(participant_id, pool, cfg.participants.Of(pool));
  // person near the centre; start behind it along -x, goal beyond it along +x
  const Eigen::Vector2d p(Draw(rng, cfg.person_x), Draw(rng, cfg.person_y));
  const Eigen::Vector2d start = p + Eigen::Vector2d(-Draw(rng, cfg.start_distance),
                                                    Draw(rng, cfg.start_lateral));
  sc.goal = p + Eigen::Vector2d(Draw(rng, cfg.goal_distance), Draw(rng, cfg.goal_lateral));
  sc.goal_radius = cfg.goal_radius;
  const Eigen::Vector2d to_goal = sc.goal - start;
  sc.start = Pose2(start, WrapAngle(std::atan2(to_goal.y(), to_goal.x()) +
                                    rng.Uniform(-1, 1) * cfg.start_heading_jitter_deg * kDeg));
  // the person faces the robot's start
  const Eigen::Vector2d to_start = start - p;
  sc.person = Pose2(p, WrapAngle(std::atan2(to_start.y(), to_start.x()) +
                                 rng.Uniform(-1, 1) * cfg.person_facing_jitter_deg * kDeg));
  // none: stands still, or one of cfg.distractors, equally likely (the default list gives the
  // motions earlier versions drew from the same draw)
  const bool distract = rng.Bernoulli(cfg.distractor_probability);
  const auto kind = size_t(rng.UniformInt(0, int64_t(cfg.distractors.size()) - 1));
  sc.distractor = gesture == Gesture::kNone && distract ? ParseDistractor(cfg.distractors[kind])
                                                        : Distractor::kNone;
  // follow: end region along person -> goal, shifted to the side the person turns through
  // (their original left = the right of the walking direction)
  const Eigen::Vector2d dir = (sc.goal - p).normalized();
  const Eigen::Vector2d right(dir.y(), -dir.x());
  sc.follow_end = p + cfg.follow_end_fraction * (sc.goal - p) + cfg.follow_end_lateral * right;
  sc.follow_end_radius = cfg.follow_end_radius;
  if (cfg.bystanders.count > 0) {
    const SceneLayout layout = MakeLayout(room);
    sc.bystanders = BystanderPlacer(cfg.bystanders, cfg.participants, layout, sc, seed).Place();
  }
  return sc;
}

void ValidateScenario(const Scenario& sc, const RobotConfig& robot, const SceneLayout& L) {
  Require(sc.start.IsFinite(), "scenario.start must be finite");
  Require(Finite(sc.goal), "scenario.goal must be finite");
  Require(sc.person.IsFinite(), "scenario.person must be finite");
  Require(sc.goal_radius > 0, "scenario.goal_radius must be > 0, got {}", sc.goal_radius);
  Require(sc.participant_id >= 0, "scenario.participant_id must be >= 0, got {}",
          sc.participant_id);
  DimsFor(sc.style);
  Require(sc.style.duration >= 0.5 && sc.style.duration <= 10,
          "scenario.style.duration must be in [0.5, 10] s, got {}", sc.style.duration);
  Require(sc.style.onset_delay >= 0, "scenario.style.onset_delay must be >= 0, got {}",
          sc.style.onset_delay);
  Require(sc.style.walk_speed > 0 && sc.style.speed > 0 && sc.style.arc_radius > 0,
          "scenario.style walk_speed, speed and arc_radius must be > 0");
  // the robot's start footprint must be clear of walls and obstacles
  const geom2::Rect base{robot.base_centre(sc.start), 0.5 * robot.length, 0.5 * robot.width,
                         sc.start.theta};
  for (const StaticObstacle& o : L.obstacles) {
    const double d =
        o.kind == StaticObstacle::Kind::kCircle
            ? geom2::RectSegment(base, o.centre, o.centre) - o.radius
            : geom2::RectRect(base, geom2::Rect{o.centre, o.half_x, o.half_y, o.yaw});
    Require(d > 0, "scenario.start ({:.2f}, {:.2f}): the robot footprint overlaps '{}'",
            sc.start.x, sc.start.y, o.name);
  }
  // the goal and the person need room for the robot / a body
  int nearest = -1;
  const double margin = 0.5 * std::min(robot.length, robot.width);
  const double dg = PointClearance(L, sc.goal, &nearest);
  Require(dg >= margin,
          "scenario.goal ({:.2f}, {:.2f}) is inside or within {:.2f} m of a wall/obstacle ('{}')",
          sc.goal.x(), sc.goal.y(), margin, nearest >= 0 ? L.obstacles[nearest].name : "");
  const double dp = PointClearance(L, sc.person.translation(), &nearest);
  Require(dp >= 0.3, "scenario.person ({:.2f}, {:.2f}) is inside or within 0.3 m of '{}'",
          sc.person.x, sc.person.y, nearest >= 0 ? L.obstacles[nearest].name : "");
  RequireOnFloor(L, sc.start.translation(), "start");
  RequireOnFloor(L, sc.goal, "goal");
  RequireOnFloor(L, sc.person.translation(), "person");
  Require(sc.bystanders.size() <= size_t(kMaxBystanders),
          "scenario.bystanders: at most {} people, got {}", kMaxBystanders, sc.bystanders.size());
  for (size_t i = 0; i < sc.bystanders.size(); ++i) {
    const Bystander& b = sc.bystanders[i];
    Require(b.pose.IsFinite() && Finite(b.a) && Finite(b.b) && std::isfinite(b.speed),
            "scenario.bystanders[{}] must be finite", i);
    RequireOnFloor(L, b.pose.translation(), "bystanders[].pose");
    DimsFor(b.style);
    if (b.kind == BystanderKind::kWalker) {
      Require(b.speed > 0 && b.speed <= 3, "scenario.bystanders[{}].speed must be in (0, 3] m/s",
              i);
      RequireOnFloor(L, b.a, "bystanders[].a");
      RequireOnFloor(L, b.b, "bystanders[].b");
    }
    if (b.kind == BystanderKind::kGestureAway)
      Require(b.period_s >= 3 && b.first_onset_s >= 0,
              "scenario.bystanders[{}]: period_s must be >= 3 and first_onset_s >= 0", i);
  }
  if (sc.gesture == Gesture::kFollow) {
    Require(Finite(sc.follow_end) && sc.follow_end_radius > 0,
            "scenario.follow_end must be finite with follow_end_radius > 0");
    RequireOnFloor(L, sc.follow_end, "follow_end");
  }
}

}  // namespace g2p::sim
