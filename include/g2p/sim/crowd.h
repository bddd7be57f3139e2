#pragma once
/// How the bystanders walk: a predictive social-force model with a no-contact rule.
///
/// Each walker relaxes toward its preferred velocity (its current turning point at its preferred
/// speed) within `relax_s` (Helbing & Molnar 1995). Every other agent (the robot, the gesturing
/// person, the other bystanders) pushes it away with A exp(-(d - r) / B), where d is their
/// distance at the predicted closest approach (both at constant velocity, at most `horizon_s`
/// ahead: Zanlungo, Ikeda & Kanda 2011) and r the sum of the radii; the push points from the other
/// agent's predicted position to the walker's; for someone ahead (in the walking direction) a share
/// `sidestep` of it (times how squarely ahead they are) turns to the walker's right, so two people
/// meeting head on step aside instead of stalling. Walls and obstacles push the same way on the
/// walker's clearance (wall_a, wall_b). The speed is capped at `max_speed_factor` x preferred.
/// On top, a hard rule: a step that would bring the walker into contact with anyone (discs) is
/// not taken; the walker stops where it is that step (it waits, and the force turns it aside).
/// So a walker never walks through the robot or another person; the robot can still drive into
/// a waiting walker (a collision the judge counts).
/// At a turning point a walker pauses `pause_s`, then heads for the other one.
///
/// Deterministic (no noise): the same inputs give the same steps.

#include <Eigen/Core>
#include <span>

#include "g2p/sim/scene.h"

namespace g2p::sim {

/// Someone the walkers avoid: a disc moving at constant velocity (world frame).
struct CrowdAgent {
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  Eigen::Vector2d v = Eigen::Vector2d::Zero();
  double radius = 0.3;  // m
};

/// One walking bystander's state.
struct Walker {
  Eigen::Vector2d p = Eigen::Vector2d::Zero();  // position (world)
  Eigen::Vector2d v = Eigen::Vector2d::Zero();  // velocity (world)
  double yaw = 0.0;            // facing: follows the direction of travel
  double radius = 0.3;         // m, body disc
  double speed = 1.1;          // m/s, preferred
  Eigen::Vector2d a = Eigen::Vector2d::Zero(), b = Eigen::Vector2d::Zero();  // turning points
  bool to_b = true;            // heading for b (else a)
  double pause_until = -1.0;   // s: waits at a turning point until then
  double gait_phase = 0.0;     // rad, advanced with the distance walked
  double waited_s = 0.0;       // s spent stopped by the no-contact rule (for tests and logs)
};

struct CrowdParams {
  double relax_s = 0.5;          // s, relaxation time toward the preferred velocity
  double a = 2.2;                // m/s^2, strength of the push from another agent
  double b = 0.35;               // m, its range
  double horizon_s = 2.5;        // s, the longest look-ahead of the closest approach
  double sidestep = 0.8;         // share of the push turned to the walker's right for people ahead
  double wall_a = 3.0;           // m/s^2, push from walls and obstacles
  double wall_b = 0.2;           // m, its range
  double max_speed_factor = 1.3; // speed cap as a multiple of the preferred speed
  double pause_s = 1.0;          // s at a turning point
  double arrive_m = 0.3;         // m: a turning point is reached this close
  double turn_rate = 4.0;        // rad/s, how fast the facing follows the direction of travel
};

/// Advances every walker by dt at time t (s): forces from `others`, from the other walkers (at
/// their positions before this step) and from `layout`; then the no-contact rule against both.
void StepWalkers(std::span<Walker> walkers, std::span<const CrowdAgent> others,
                 const SceneLayout& layout, const CrowdParams& params, double t, double dt);

}  // namespace g2p::sim
