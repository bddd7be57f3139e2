#include "g2p/sim/config.h"

#include <cmath>

#include "g2p/sim/person.h"

namespace g2p::sim {

namespace {
void RequireRgb(const std::array<double, 3>& c, const char* name) {
  for (double v : c)
    Require(std::isfinite(v) && v >= 0 && v <= 1, "{} components must be in [0, 1]", name);
}
void RequireRange(const std::array<double, 2>& r, const char* name) {
  Require(std::isfinite(r[0]) && std::isfinite(r[1]) && r[0] <= r[1],
          "{} must be [lo, hi] with lo <= hi, got [{}, {}]", name, r[0], r[1]);
}
}  // namespace

void RoomConfig::Validate() const {
  // finite and bounded: an infinite room once made `run` spin forever building its floor
  Require(width > 0 && depth > 0 && width <= 1000 && depth <= 1000,
          "room width and depth must be in (0, 1000] m (got {}, {})", width, depth);
  Require(wall_height > 0 && wall_height <= 100, "room wall_height must be in (0, 100] m, got {}",
          wall_height);
  Require(wall_thickness > 0 && wall_thickness <= 10,
          "room wall_thickness must be in (0, 10] m, got {}", wall_thickness);
  Require(floor_tile > 0 && width / floor_tile * (depth / floor_tile) <= 1e6,
          "room floor_tile must be > 0 m and give at most 1e6 tiles, got {} m ({:.3g} tiles)",
          floor_tile, width / floor_tile * (depth / floor_tile));
  RequireRgb(floor_rgb1, "room floor_rgb1");
  RequireRgb(floor_rgb2, "room floor_rgb2");
  RequireRgb(wall_rgb, "room wall_rgb");
  Require(map_occupied_threshold >= 1 && map_occupied_threshold <= 100,
          "room map_occupied_threshold must be in [1, 100], got {}", map_occupied_threshold);
  for (const PillarConfig& p : pillars) p.Validate();
  for (const TableConfig& t : tables) t.Validate();
}

void RobotConfig::Validate() const {
  RobotDescription::Validate();
  Require(noise_v_std >= 0 && noise_w_std >= 0, "robot noise std must be >= 0");
  Require(moving_threshold > 0, "robot moving_threshold must be > 0, got {}", moving_threshold);
  RequireRgb(rgb, "robot rgb");
}

void CameraFaultsConfig::Validate() const {
  Require(std::isfinite(rate_hz) && rate_hz >= 0 && rate_hz <= 100,
          "camera faults rate_hz must be in [0, 100], got {}", rate_hz);
  Require(std::isfinite(duration_s[0]) && duration_s[0] > 0 && duration_s[0] <= duration_s[1] &&
              duration_s[1] <= 3600,
          "camera faults duration_s must be [lo, hi] with 0 < lo <= hi <= 3600, got [{}, {}]",
          duration_s[0], duration_s[1]);
  Require(!kinds.empty(), "camera faults kinds must list at least one of drop, freeze, black");
  for (const std::string& k : kinds)
    Require(k == "drop" || k == "freeze" || k == "black",
            "camera faults kinds: unknown kind '{}' (known: drop, freeze, black)", k);
}

void CameraConfig::Validate() const {
  faults.Validate();
  Require(resolution >= 8 && resolution <= 1024, "camera resolution must be in [8, 1024], got {}",
          resolution);
  Require(height > 0 && height < 3, "camera height must be in (0, 3) m, got {}", height);
  Require(fovy_deg > 1 && fovy_deg < 170, "camera fovy_deg must be in (1, 170), got {}", fovy_deg);
  Require(std::abs(tilt_deg) < 80, "camera tilt_deg must be in (-80, 80), got {}", tilt_deg);
}

void LidarConfig::Validate() const {
  Require(beams > 0 && beams <= 100000, "lidar beams must be in [1, 100000], got {}", beams);
  Require(range_min >= 0 && range_max > range_min,
          "lidar needs 0 <= range_min < range_max (got {}, {})", range_min, range_max);
  Require(!heights.empty(), "lidar heights must list at least one scan plane");
  for (double h : heights)
    Require(h > 0 && h < 3, "lidar heights must be in (0, 3) m, got {}", h);
  Require(noise_std >= 0, "lidar noise_std must be >= 0, got {}", noise_std);
  Require(dropout >= 0 && dropout <= 1, "lidar dropout must be in [0, 1], got {}", dropout);
}

void OccupancyConfig::Validate() const {
  Require(size > 0 && size <= 4096 && size % 2 == 0,
          "occupancy size must be even and in [2, 4096], got {}", size);
  Require(resolution > 0 && std::isfinite(resolution), "occupancy resolution must be > 0, got {}",
          resolution);
}

void ParticipantRanges::Validate() const {
  Require(std::isfinite(height_mean) && std::isfinite(height_sd) && height_sd >= 0,
          "height_mean must be finite and height_sd >= 0");
  RequireRange(height, "height");
  Require(height[0] > 0.5 && height[1] < 2.5, "height must lie in (0.5, 2.5) m, got [{}, {}]",
          height[0], height[1]);
  for (const auto& [r, name] : {std::pair{&leg_ratio, "leg_ratio"}, {&arm_ratio, "arm_ratio"},
                                {&shoulder_ratio, "shoulder_ratio"}, {&girth, "girth"},
                                {&speed, "speed"}, {&walk_speed, "walk_speed"},
                                {&arc_radius, "arc_radius"}, {&amplitude, "amplitude"}}) {
    RequireRange(*r, name);
    Require((*r)[0] > 0, "{} must be > 0, got [{}, {}]", name, (*r)[0], (*r)[1]);
  }
  for (const auto& [r, name] :
       {std::pair{&skin, "skin"}, {&shirt_saturation, "shirt_saturation"},
        {&shirt_value, "shirt_value"}, {&shirt_grey_value, "shirt_grey_value"},
        {&reach, "reach"}}) {
    RequireRange(*r, name);
    Require((*r)[0] >= 0 && (*r)[1] <= 1, "{} must lie in [0, 1], got [{}, {}]", name, (*r)[0],
            (*r)[1]);
  }
  Require(reach[0] > 0, "reach must be > 0 (an arm that never moves is no gesture)");
  Require(shirt_grey_probability >= 0 && shirt_grey_probability <= 1,
          "shirt_grey_probability must be in [0, 1], got {}", shirt_grey_probability);
  RequireRange(onset_delay, "onset_delay");
  Require(onset_delay[0] >= 0, "onset_delay must be >= 0 s");
  RequireRange(duration, "duration");
  Require(duration[0] >= 0.6 && duration[1] <= 10, "duration must lie in [0.6, 10] s");
  RequireRange(follow_hold, "follow_hold");
  Require(follow_hold[0] > 0, "follow_hold must be > 0 s");
  RequireRange(lean_deg, "lean_deg");
  Require(lean_deg[0] >= 0 && lean_deg[1] <= 45, "lean_deg must lie in [0, 45]");
}

ParticipantRanges ParticipantPools::Hard() {
  ParticipantRanges r;
  r.height_sd = 0.14;
  r.height = {1.40, 2.10};
  r.leg_ratio = {0.88, 1.12};
  r.arm_ratio = {0.88, 1.12};
  r.shoulder_ratio = {0.84, 1.20};
  r.girth = {0.85, 1.45};
  r.shirt_saturation = {0.3, 0.95};
  r.shirt_value = {0.3, 0.97};
  r.shirt_grey_probability = 0.4;
  r.onset_delay = {0.2, 2.2};
  r.duration = {1.6, 3.8};
  r.follow_hold = {1.3, 2.8};
  r.amplitude = {0.7, 1.1};
  r.reach = {0.6, 1.0};
  r.speed = {0.6, 1.5};
  r.lean_deg = {0.0, 20.0};
  r.walk_speed = {0.8, 1.5};
  r.arc_radius = {3.2, 6.5};
  return r;
}

void ScenarioConfig::Validate() const {
  RequireRange(person_x, "person_x");
  RequireRange(person_y, "person_y");
  RequireRange(start_distance, "start_distance");
  RequireRange(start_lateral, "start_lateral");
  RequireRange(goal_distance, "goal_distance");
  RequireRange(goal_lateral, "goal_lateral");
  Require(start_distance[0] > 0 && goal_distance[0] > 0,
          "start_distance and goal_distance must be > 0 m");
  Require(distractor_probability >= 0 && distractor_probability <= 1,
          "distractor_probability must be in [0, 1], got {}", distractor_probability);
  Require(!distractors.empty(), "distractors must list at least one motion");
  for (const std::string& d : distractors)
    Require(FindDistractor(d).value_or(Distractor::kNone) != Distractor::kNone,
            "distractors: unknown motion '{}' (known: touch_face, cross_arms, shift, wave_away)", d);
  Require(goal_radius > 0, "goal_radius must be > 0 m, got {}", goal_radius);
  Require(follow_end_fraction > 0 && follow_end_fraction <= 1.5,
          "follow_end_fraction must be in (0, 1.5], got {}", follow_end_fraction);
  Require(follow_end_radius > 0, "follow_end_radius must be > 0 m, got {}", follow_end_radius);
  bystanders.Validate();
}

void BystanderConfig::Validate() const {
  Require(count >= 0 && count <= kMaxBystanders, "bystanders.count must be in [0, {}], got {}",
          kMaxBystanders, count);
  Require(!kinds.empty(), "bystanders.kinds must list at least one kind");
  for (const std::string& k : kinds)
    Require(k == "walker" || k == "standing" || k == "pair" || k == "gesture_away",
            "bystanders.kinds: unknown kind '{}' (known: walker, standing, pair, gesture_away)",
            k);
  RequireRange(walk_speed, "bystanders.walk_speed");
  Require(walk_speed[0] > 0 && walk_speed[1] <= 3,
          "bystanders.walk_speed must lie in (0, 3] m/s, got [{}, {}]", walk_speed[0],
          walk_speed[1]);
  Require(std::isfinite(route_clearance_m) && route_clearance_m >= 0,
          "bystanders.route_clearance_m must be >= 0, got {}", route_clearance_m);
  Require(std::isfinite(person_clearance_m) && person_clearance_m >= 0.6,
          "bystanders.person_clearance_m must be >= 0.6, got {}", person_clearance_m);
  Require(std::isfinite(wall_margin_m) && wall_margin_m >= 0.3,
          "bystanders.wall_margin_m must be >= 0.3, got {}", wall_margin_m);
  Require(std::isfinite(pair_distance_m) && pair_distance_m >= 0.6 && pair_distance_m <= 3,
          "bystanders.pair_distance_m must be in [0.6, 3], got {}", pair_distance_m);
  Require(std::isfinite(gesture_period_s) && gesture_period_s >= 3,
          "bystanders.gesture_period_s must be >= 3, got {}", gesture_period_s);
  Require(pool == "train" || pool == "eval" || pool == "hard",
          "bystanders.pool must be train, eval or hard, got '{}'", pool);
}

}  // namespace g2p::sim
