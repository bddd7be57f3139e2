#include "g2p/grid/distance_field.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>

#include "g2p/core/error.h"

// counts heap allocations so that the tests can check that Update/Evaluate allocate nothing
static std::atomic<long> g_allocations{0};
void* operator new(size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }

namespace g2p::grid {
namespace {

// cells >= 65 (or unknown, when asked) are obstacles
bool IsObstacle(int8_t v, bool unknown_is_occupied) {
  return v >= 65 || (unknown_is_occupied && v == OccupancyGrid::kUnknown);
}

// the definition, by brute force over all cell pairs
double BruteForce(const OccupancyGrid& g, int cx, int cy, const DistanceFieldOptions& o) {
  const bool occ = IsObstacle(g.at(cx, cy), o.unknown_is_occupied);
  double best = -1.0;
  bool any_obstacle = false;
  for (int y = 0; y < g.height(); ++y) {
    for (int x = 0; x < g.width(); ++x) {
      const bool other = IsObstacle(g.at(x, y), o.unknown_is_occupied);
      any_obstacle |= other;
      if (other == occ) continue;
      const double d2 = double(x - cx) * (x - cx) + double(y - cy) * (y - cy);
      if (best < 0.0 || d2 < best) best = d2;
    }
  }
  if (!any_obstacle) return o.max_distance;
  const double d =
      best < 0.0 ? o.max_distance : std::min(std::sqrt(best) * g.resolution(), o.max_distance);
  return occ ? -d : d;
}

OccupancyGrid RandomGrid(int w, int h, double p_occupied, double p_unknown, std::mt19937& rng) {
  OccupancyGrid g(w, h, 0.05, Pose2(0.4, -0.7, 0.3), OccupancyGrid::kFree);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int8_t& c : g.mutable_data()) {
    const double r = u(rng);
    c = r < p_occupied ? 100 : (r < p_occupied + p_unknown ? OccupancyGrid::kUnknown : 0);
  }
  return g;
}

void ExpectMatchesBruteForce(const OccupancyGrid& g, const DistanceFieldOptions& o) {
  const DistanceField df(g, o);
  ASSERT_EQ(df.width(), g.width());
  ASSERT_EQ(df.height(), g.height());
  int negative = 0, positive = 0;
  for (int cy = 0; cy < g.height(); ++cy) {
    for (int cx = 0; cx < g.width(); ++cx) {
      const double expected = BruteForce(g, cx, cy, o);
      ASSERT_EQ(df.AtCell(cx, cy), expected)
          << "cell (" << cx << ", " << cy << ") of " << g.width() << " x " << g.height();
      negative += expected < 0;
      positive += expected > 0;
    }
  }
  // every cell is strictly signed: free > 0, obstacle < 0
  EXPECT_EQ(negative + positive, int(g.size()));
}

TEST(DistanceField, EqualsBruteForceOnRandomGrids) {
  std::mt19937 rng(1234);
  const int sizes[][2] = {{1, 1}, {1, 17}, {23, 1}, {2, 2}, {7, 5}, {32, 32}, {41, 13}, {9, 64}};
  const double densities[] = {0.02, 0.2, 0.5, 0.9};
  for (const auto& s : sizes) {
    for (const double p : densities) {
      const OccupancyGrid g = RandomGrid(s[0], s[1], p, 0.1, rng);
      ExpectMatchesBruteForce(g, {});
      DistanceFieldOptions o;
      o.unknown_is_occupied = true;
      ExpectMatchesBruteForce(g, o);
    }
  }
}

TEST(DistanceField, EqualsBruteForceWithBlocksAndClamp) {
  // thick obstacles exercise the inside transform; a small max_distance exercises the clamp
  std::mt19937 rng(99);
  OccupancyGrid g(60, 45, 0.1, {}, OccupancyGrid::kFree);
  std::uniform_int_distribution<int> ux(0, 59), uy(0, 44), us(1, 15);
  for (int b = 0; b < 6; ++b) {
    const int x0 = ux(rng), y0 = uy(rng), sx = us(rng), sy = us(rng);
    for (int y = y0; y < std::min(45, y0 + sy); ++y) {
      for (int x = x0; x < std::min(60, x0 + sx); ++x) g.at(x, y) = 100;
    }
  }
  ExpectMatchesBruteForce(g, {});
  DistanceFieldOptions o;
  o.max_distance = 0.45;
  ExpectMatchesBruteForce(g, o);
}

TEST(DistanceField, SingleObstacleIsEuclidean) {
  OccupancyGrid g(11, 9, 0.2, {}, OccupancyGrid::kFree);
  g.at(5, 4) = 100;
  const DistanceField df(g);
  EXPECT_DOUBLE_EQ(df.AtCell(5, 4), -0.2);  // nearest free centre is one cell away
  EXPECT_DOUBLE_EQ(df.AtCell(8, 0), 0.2 * 5.0);
  EXPECT_DOUBLE_EQ(df.AtCell(0, 0), 0.2 * std::sqrt(25.0 + 16.0));
}

TEST(DistanceField, EmptyAndFullGrids) {
  DistanceFieldOptions o;
  o.max_distance = 3.0;
  const OccupancyGrid empty(13, 7, 0.1, {}, OccupancyGrid::kFree);
  const DistanceField de(empty, o);
  for (double v : de.values()) EXPECT_EQ(v, 3.0);
  // unknown counts as free by default
  const OccupancyGrid unknown(13, 7, 0.1, {}, OccupancyGrid::kUnknown);
  const DistanceField du(unknown, o);
  for (double v : du.values()) EXPECT_EQ(v, 3.0);
  o.unknown_is_occupied = true;
  const DistanceField duo(unknown, o);
  for (double v : duo.values()) EXPECT_EQ(v, -3.0);
  const OccupancyGrid full(13, 7, 0.1, {}, OccupancyGrid::kOccupied);
  const DistanceField df(full);
  for (double v : df.values()) EXPECT_EQ(v, -10.0);
}

TEST(DistanceField, InterpolationMatchesCellCentresAndIsContinuous) {
  std::mt19937 rng(5);
  OccupancyGrid g = RandomGrid(30, 20, 0.15, 0.0, rng);
  g.set_origin(Pose2(2.0, -1.0, 0.7));
  const DistanceField df(g);
  for (int cy = 0; cy < g.height(); ++cy) {
    for (int cx = 0; cx < g.width(); ++cx) {
      EXPECT_NEAR(df.Distance(g.CellCenter(cx, cy)), df.AtCell(cx, cy), 1e-12);
    }
  }
  // along a long line crossing many cell edges, steps of 1e-4 m change the value by at most
  // (largest neighbour difference / resolution) * step * sqrt(2)
  double max_jump = 0.0;
  for (int cy = 0; cy < g.height(); ++cy) {
    for (int cx = 0; cx + 1 < g.width(); ++cx) {
      max_jump = std::max(max_jump, std::abs(df.AtCell(cx + 1, cy) - df.AtCell(cx, cy)));
    }
  }
  for (int cy = 0; cy + 1 < g.height(); ++cy) {
    for (int cx = 0; cx < g.width(); ++cx) {
      max_jump = std::max(max_jump, std::abs(df.AtCell(cx, cy + 1) - df.AtCell(cx, cy)));
    }
  }
  const double step = 1e-4;
  const double bound = 2.0 * max_jump / g.resolution() * step + 1e-12;
  const Eigen::Vector2d a = g.GridToWorld({-3.0, -2.0}), b = g.GridToWorld({33.0, 23.0});
  const int n = int((b - a).norm() / step);
  double prev = df.Distance(a);
  for (int i = 1; i <= n; ++i) {
    const double v = df.Distance(a + (b - a) * (double(i) / n));
    ASSERT_LE(std::abs(v - prev), bound) << "jump at step " << i;
    prev = v;
  }
}

TEST(DistanceField, GradientAndHessianMatchFiniteDifferences) {
  std::mt19937 rng(11);
  OccupancyGrid g = RandomGrid(25, 18, 0.2, 0.0, rng);
  g.set_origin(Pose2(-0.5, 1.5, -2.1));
  const DistanceField df(g);
  std::uniform_real_distribution<double> ux(0.6, 24.4), uy(0.6, 17.4);
  const double h = 1e-6;
  int checked = 0;
  while (checked < 300) {
    const Eigen::Vector2d gc(ux(rng), uy(rng));
    // stay away from the kinks on the lines through cell centres (half-integers)
    const double fu = gc.x() - 0.5 - std::floor(gc.x() - 0.5);
    const double fv = gc.y() - 0.5 - std::floor(gc.y() - 0.5);
    if (fu < 1e-3 || fu > 1 - 1e-3 || fv < 1e-3 || fv > 1 - 1e-3) continue;
    const Eigen::Vector2d p = g.GridToWorld(gc);
    Eigen::Vector2d grad;
    Eigen::Matrix2d hess;
    const double value = df.Evaluate(p, &grad, &hess);
    EXPECT_DOUBLE_EQ(value, df.Distance(p));
    for (int i = 0; i < 2; ++i) {
      const Eigen::Vector2d e = Eigen::Vector2d::Unit(i) * h;
      const double fd = (df.Distance(p + e) - df.Distance(p - e)) / (2 * h);
      EXPECT_NEAR(grad(i), fd, 1e-6) << "gradient " << i << " at grid point " << gc.transpose();
      Eigen::Vector2d gp, gm;
      df.Evaluate(p + e, &gp);
      df.Evaluate(p - e, &gm);
      const Eigen::Vector2d hfd = (gp - gm) / (2 * h);
      EXPECT_NEAR(hess(0, i), hfd(0), 1e-5) << "hessian col " << i;
      EXPECT_NEAR(hess(1, i), hfd(1), 1e-5) << "hessian col " << i;
    }
    EXPECT_DOUBLE_EQ(hess(0, 1), hess(1, 0));
    ++checked;
  }
}

TEST(DistanceField, OutsideTheGridClampsToTheEdge) {
  std::mt19937 rng(3);
  OccupancyGrid g = RandomGrid(12, 10, 0.2, 0.0, rng);
  g.set_origin(Pose2(1.0, 1.0, 0.4));
  const DistanceField df(g);
  // to the left of the grid (grid x < 0): the value of the left edge's interpolant
  for (double gy : {0.2, 3.3, 7.7, 9.9}) {
    const Eigen::Vector2d outside = g.GridToWorld({-2.5, gy});
    const Eigen::Vector2d edge = g.GridToWorld({0.5, gy});
    EXPECT_NEAR(df.Distance(outside), df.Distance(edge), 1e-12);
    // the gradient has no component along the grid's x axis there
    Eigen::Vector2d grad;
    Eigen::Matrix2d hess;
    df.Evaluate(outside, &grad, &hess);
    const Eigen::Vector2d grid_x = g.origin().RotateVector({1.0, 0.0});
    EXPECT_NEAR(grad.dot(grid_x), 0.0, 1e-12);
    EXPECT_NEAR(hess.norm(), 0.0, 1e-12);
  }
  // beyond a corner: the corner cell's value, zero gradient
  Eigen::Vector2d grad;
  const double corner = df.Evaluate(g.GridToWorld({15.0, 14.0}), &grad);
  EXPECT_EQ(corner, df.AtCell(11, 9));
  EXPECT_EQ(grad.norm(), 0.0);
}

TEST(DistanceField, UpdateReusesBuffersAndEvaluateDoesNotAllocate) {
  std::mt19937 rng(8);
  const OccupancyGrid a = RandomGrid(64, 48, 0.1, 0.05, rng);
  const OccupancyGrid b = RandomGrid(64, 48, 0.3, 0.05, rng);
  DistanceField df(a);
  const double* before = df.values().data();
  const long allocations = g_allocations.load();
  df.Update(b);
  Eigen::Vector2d grad;
  Eigen::Matrix2d hess;
  double sum = 0.0;
  for (int i = 0; i < 100; ++i) sum += df.Evaluate(b.GridToWorld({0.3 * i, 0.2 * i}), &grad, &hess);
  EXPECT_EQ(g_allocations.load(), allocations) << "Update/Evaluate allocated";
  EXPECT_EQ(df.values().data(), before);
  EXPECT_TRUE(std::isfinite(sum));
  EXPECT_EQ(df.values(), DistanceField(b).values());
  // a different size reallocates and is still right
  const OccupancyGrid c = RandomGrid(17, 70, 0.1, 0.0, rng);
  df.Update(c);
  EXPECT_EQ(df.values(), DistanceField(c).values());
  EXPECT_EQ(df.width(), 17);
}

TEST(DistanceField, DefaultConstructedIsFarEverywhere) {
  const DistanceField df;
  Eigen::Vector2d grad(1, 1);
  EXPECT_EQ(df.Evaluate({1.0, 2.0}, &grad), 10.0);
  EXPECT_EQ(grad.norm(), 0.0);
}

TEST(DistanceField, RejectsAnEmptyGrid) {
  const OccupancyGrid empty;
  EXPECT_THROW(DistanceField{empty}, Error);
}

}  // namespace
}  // namespace g2p::grid
