#include <cmath>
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

}  // namespace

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
  // none: stands still, or one of the motions that are not a gesture, equally likely
  const bool distract = rng.Bernoulli(cfg.distractor_probability);
  const int kind = rng.UniformInt(1, 4);
  sc.distractor = gesture == Gesture::kNone && distract ? static_cast<Distractor>(kind)
                                                        : Distractor::kNone;
  // follow: end region along person -> goal, shifted to the side the person turns through
  // (their original left = the right of the walking direction)
  const Eigen::Vector2d dir = (sc.goal - p).normalized();
  const Eigen::Vector2d right(dir.y(), -dir.x());
  sc.follow_end = p + cfg.follow_end_fraction * (sc.goal - p) + cfg.follow_end_lateral * right;
  sc.follow_end_radius = cfg.follow_end_radius;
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
  if (sc.gesture == Gesture::kFollow) {
    Require(Finite(sc.follow_end) && sc.follow_end_radius > 0,
            "scenario.follow_end must be finite with follow_end_radius > 0");
    RequireOnFloor(L, sc.follow_end, "follow_end");
  }
}

}  // namespace g2p::sim
