#pragma once
// Planar distance helpers for clearance (internal to sim).

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>

namespace g2p::sim::geom2 {

using Eigen::Vector2d;

/// An oriented rectangle: centre, half sizes along its own axes, yaw.
struct Rect {
  Vector2d c;
  double hx, hy, yaw;
  std::array<Vector2d, 4> Corners() const {
    const double cs = std::cos(yaw), sn = std::sin(yaw);
    const Vector2d ax(cs * hx, sn * hx), ay(-sn * hy, cs * hy);
    return {c + ax + ay, c - ax + ay, c - ax - ay, c + ax - ay};
  }
  bool Contains(const Vector2d& p) const {
    const double cs = std::cos(yaw), sn = std::sin(yaw);
    const Vector2d d = p - c;
    return std::abs(cs * d.x() + sn * d.y()) <= hx && std::abs(-sn * d.x() + cs * d.y()) <= hy;
  }
  /// Distance from a point outside to the rectangle (0 inside).
  double PointDistance(const Vector2d& p) const {
    const double cs = std::cos(yaw), sn = std::sin(yaw);
    const Vector2d d = p - c;
    const double lx = std::abs(cs * d.x() + sn * d.y()) - hx;
    const double ly = std::abs(-sn * d.x() + cs * d.y()) - hy;
    return std::hypot(std::max(lx, 0.0), std::max(ly, 0.0));
  }
};

inline double PointSegment(const Vector2d& p, const Vector2d& a, const Vector2d& b) {
  const Vector2d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

inline double Cross(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

inline bool SegmentsIntersect(const Vector2d& a, const Vector2d& b, const Vector2d& c,
                              const Vector2d& d) {
  const double d1 = Cross(b - a, c - a), d2 = Cross(b - a, d - a);
  const double d3 = Cross(d - c, a - c), d4 = Cross(d - c, b - c);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0));
}

inline double SegmentSegment(const Vector2d& a, const Vector2d& b, const Vector2d& c,
                             const Vector2d& d) {
  if (SegmentsIntersect(a, b, c, d)) return 0.0;
  return std::min(std::min(PointSegment(a, c, d), PointSegment(b, c, d)),
                  std::min(PointSegment(c, a, b), PointSegment(d, a, b)));
}

/// Distance between a rectangle and segment [a, b] (0 when they overlap).
inline double RectSegment(const Rect& r, const Vector2d& a, const Vector2d& b) {
  if (r.Contains(a) || r.Contains(b)) return 0.0;
  const auto k = r.Corners();
  double best = 1e300;
  for (int i = 0; i < 4; ++i) best = std::min(best, SegmentSegment(k[i], k[(i + 1) % 4], a, b));
  return best;
}

/// Distance between two rectangles (0 when they overlap).
inline double RectRect(const Rect& r, const Rect& s) {
  const auto k = s.Corners();
  double best = 1e300;
  for (int i = 0; i < 4; ++i) {
    best = std::min(best, RectSegment(r, k[i], k[(i + 1) % 4]));
    if (best <= 0) return 0.0;
  }
  if (s.Contains(r.c)) return 0.0;
  return best;
}

}  // namespace g2p::sim::geom2
