#include "g2p/sim/crowd.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "g2p/core/pose2.h"

namespace g2p::sim {

namespace {

using Eigen::Vector2d;

// the push on a walker at p (velocity v) from an agent at q (velocity w); r = both radii
Vector2d Push(const Vector2d& p, const Vector2d& v, const Vector2d& q, const Vector2d& w, double r,
              const CrowdParams& c) {
  const Vector2d dp = p - q, dv = v - w;
  const double dv2 = dv.squaredNorm();
  const double tau = dv2 > 1e-9 ? std::clamp(-dp.dot(dv) / dv2, 0.0, c.horizon_s) : 0.0;
  Vector2d d = dp + tau * dv;  // where they are relative to each other at the closest approach
  double n = d.norm();
  if (n < 1e-6) {  // head on at the same point: push sideways (to the walker's right)
    d = Vector2d(v.y(), -v.x());
    n = d.norm();
    if (n < 1e-6) d = Vector2d(1, 0), n = 1;
  }
  Vector2d push = d / n;
  // someone ahead: also step aside to the right (people keep right), so that two people meeting
  // head on do not push straight back at each other and stall
  const double vn = v.norm();
  if (vn > 1e-6 && -dp.dot(v) > 0) {
    const Vector2d right(v.y() / vn, -v.x() / vn);
    push += c.sidestep * std::max(0.0, -dp.normalized().dot(v / vn)) * right;
  }
  return c.a * std::exp(-(n - r) / c.b) * push;
}

// clearance to walls and obstacles, and its gradient by central differences
Vector2d WallPush(const Vector2d& p, double radius, const SceneLayout& L, const CrowdParams& c) {
  const double h = 0.02;
  const double d = PointClearance(L, p);
  const Vector2d g((PointClearance(L, p + Vector2d(h, 0)) - PointClearance(L, p - Vector2d(h, 0))) /
                       (2 * h),
                   (PointClearance(L, p + Vector2d(0, h)) - PointClearance(L, p - Vector2d(0, h))) /
                       (2 * h));
  const double gn = g.norm();
  if (gn < 1e-9) return Vector2d::Zero();
  return c.wall_a * std::exp(-(d - radius) / c.wall_b) * g / gn;
}

}  // namespace

void StepWalkers(std::span<Walker> walkers, std::span<const CrowdAgent> others,
                 const SceneLayout& L, const CrowdParams& c, double t, double dt) {
  // everyone's positions before this step, so the order of the walkers does not matter
  static thread_local std::vector<CrowdAgent> before;  // no allocation after the first step
  before.clear();
  for (const Walker& w : walkers) before.push_back({w.p, w.v, w.radius});
  for (size_t i = 0; i < walkers.size(); ++i) {
    Walker& w = walkers[i];
    const Vector2d target = w.to_b ? w.b : w.a;
    if ((target - w.p).norm() <= c.arrive_m && w.pause_until < 0) {
      w.pause_until = t + c.pause_s;  // arrived: pause, then head back
      w.to_b = !w.to_b;
    }
    const bool paused = w.pause_until >= 0 && t < w.pause_until;
    if (!paused) w.pause_until = -1.0;
    const Vector2d goal = w.to_b ? w.b : w.a;
    const Vector2d to = goal - w.p;
    const Vector2d v_pref = paused || to.norm() < 1e-9 ? Vector2d::Zero()
                                                       : Vector2d(w.speed * to / to.norm());
    Vector2d f = (v_pref - w.v) / c.relax_s;
    for (const CrowdAgent& o : others) f += Push(w.p, w.v, o.p, o.v, w.radius + o.radius, c);
    for (size_t j = 0; j < before.size(); ++j)
      if (j != i) f += Push(w.p, w.v, before[j].p, before[j].v, w.radius + before[j].radius, c);
    f += WallPush(w.p, w.radius, L, c);
    Vector2d v = w.v + dt * f;
    const double cap = c.max_speed_factor * w.speed;
    if (v.norm() > cap) v *= cap / v.norm();
    if (paused) v *= 0.5;  // standing at the turning point
    Vector2d p = w.p + dt * v;
    // the no-contact rule: never step into anyone
    bool blocked = false;
    for (const CrowdAgent& o : others)
      blocked = blocked || (p - o.p).norm() < w.radius + o.radius;
    for (size_t j = 0; j < before.size(); ++j)
      blocked = blocked || (j != i && (p - before[j].p).norm() < w.radius + before[j].radius);
    if (blocked) {
      v = Vector2d::Zero();
      p = w.p;
      w.waited_s += dt;
    }
    const double moved = (p - w.p).norm();
    w.p = p;
    w.v = v;
    // the facing follows the direction of travel at a bounded turn rate
    if (v.norm() > 0.1) {
      const double want = std::atan2(v.y(), v.x());
      const double dyaw = WrapAngle(want - w.yaw);
      w.yaw = WrapAngle(w.yaw + std::clamp(dyaw, -c.turn_rate * dt, c.turn_rate * dt));
    }
    // two steps per stride of ~0.75 m
    w.gait_phase += std::numbers::pi * moved / 0.75;
  }
}

}  // namespace g2p::sim
