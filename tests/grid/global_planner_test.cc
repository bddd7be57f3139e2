// The global planner: shortest and cheapest paths against a brute-force Dijkstra, the inflation
// radius, unknown cells (lethal by default, crossed with allow_unknown), the start's escape from
// the inflated band, and each refusal with its reason; on the maps the project makes.

#include "g2p/grid/global_planner.h"

#include <gtest/gtest.h>

#include <chrono>
#include <ctime>
#include <cmath>
#include <filesystem>
#include <limits>
#include <queue>
#include <random>
#include <string>
#include <vector>

#include "g2p/core/error.h"
#include "g2p/grid/benchmark.h"
#include "g2p/grid/map_io.h"
#include "test_maps.h"

namespace g2p::grid {
namespace {

namespace fs = std::filesystem;

std::string TempDir(const std::string& name) {
  const fs::path dir = fs::path(G2P_BINARY_DIR) / "tmp" / "grid_global_planner" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// Dijkstra over the same graph, written out plainly: 8-connected, no corner cutting, cells of
// clearance >= r (and known unless allow_unknown), step cost length * (1 + w exp(-k (c - r)))
double DijkstraCost(const OccupancyGrid& g, const DistanceField& f, const GlobalPlannerOptions& o,
                    int s, int t) {
  const int w = g.width(), n = int(g.size());
  auto ok = [&](int x, int y) {
    if (!g.InBounds(x, y)) return false;
    if (!o.allow_unknown && g.at(x, y) == OccupancyGrid::kUnknown) return false;
    return f.AtCell(x, y) > 0.0 && f.AtCell(x, y) >= o.inflation_radius;
  };
  std::vector<double> dist(size_t(n), std::numeric_limits<double>::infinity());
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  dist[size_t(s)] = 0.0;
  q.push({0.0, s});
  while (!q.empty()) {
    const auto [d, c] = q.top();
    q.pop();
    if (d > dist[size_t(c)]) continue;
    const int cx = c % w, cy = c / w;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if ((dx == 0 && dy == 0) || !ok(cx + dx, cy + dy)) continue;
        if (dx != 0 && dy != 0 && (!ok(cx + dx, cy) || !ok(cx, cy + dy))) continue;
        const double len = g.resolution() * std::hypot(dx, dy);
        const double c2 = f.AtCell(cx + dx, cy + dy);
        const double step = len * (1.0 + o.cost_weight * std::exp(-o.cost_decay * (c2 - o.inflation_radius)));
        const int next = (cy + dy) * w + cx + dx;
        if (d + step < dist[size_t(next)]) {
          dist[size_t(next)] = d + step;
          q.push({d + step, next});
        }
      }
  }
  return dist[size_t(t)];
}

// each cell centre of the path has at least `radius` of clearance, and consecutive centres are
// one step apart (the exact start and goal lie anywhere in their cells)
void ExpectClearPath(const GlobalPath& path, const DistanceField& f, double radius, double res) {
  ASSERT_TRUE(path.ok()) << path.message;
  const size_t n = path.points.size();
  for (size_t i = 1; i + 1 < n; ++i) {
    EXPECT_GE(f.Distance(path.points[i]), radius - 1e-9) << "point " << i;
    const double step = (path.points[i] - path.points[i - 1]).norm();
    EXPECT_LE(step, res * (i == 1 ? 1.5 : 1.0) * std::sqrt(2.0) + 1e-9) << "point " << i;
  }
  if (n >= 2) {
    EXPECT_LE((path.points[n - 1] - path.points[n - 2]).norm(), res * 1.5 * std::sqrt(2.0));
  }
}

TEST(GlobalPlanner, EmptyGridGivesTheOctileDistance) {
  const OccupancyGrid g(20, 10, 0.1, Pose2(-1.0, 2.0, 0.0), OccupancyGrid::kFree);
  const DistanceField f(g);
  GlobalPlanner planner({.inflation_radius = 0.3, .cost_weight = 0.0});
  const GlobalPath& p = planner.Plan(g, f, g.CellCenter(2, 2), g.CellCenter(12, 5));
  ASSERT_TRUE(p.ok()) << p.message;
  EXPECT_EQ(p.status, PathStatus::kOk);
  EXPECT_TRUE(p.message.empty());
  // 3 diagonal steps and 7 straight ones
  EXPECT_NEAR(p.length, 0.1 * (7 + 3 * std::sqrt(2.0)), 1e-12);
  EXPECT_NEAR(p.cost, p.length, 1e-12);
  EXPECT_EQ(p.points.size(), 11u);
  EXPECT_EQ(p.points.front(), g.CellCenter(2, 2));
  EXPECT_EQ(p.points.back(), g.CellCenter(12, 5));
  // a start and goal in one cell: the straight segment between them
  const GlobalPath& q = planner.Plan(g, f, {-0.79, 2.21}, {-0.71, 2.29});
  ASSERT_TRUE(q.ok()) << q.message;
  EXPECT_EQ(q.points.size(), 2u);
  EXPECT_NEAR(q.length, std::hypot(0.08, 0.08), 1e-12);
}

// A* (with and without the clearance cost) finds what Dijkstra finds, on random clutter
TEST(GlobalPlanner, CostEqualsDijkstraOnRandomGrids) {
  std::mt19937 rng(5);
  int compared = 0;
  for (int trial = 0; trial < 12; ++trial) {
    OccupancyGrid g(40, 30, 0.05, Pose2(), OccupancyGrid::kFree);
    for (int8_t& c : g.mutable_data()) {
      const unsigned r = rng() % 100;
      c = r < 6 ? OccupancyGrid::kOccupied : (r < 9 ? OccupancyGrid::kUnknown : OccupancyGrid::kFree);
    }
    GlobalPlannerOptions o;
    o.inflation_radius = trial % 3 == 0 ? 0.0 : 0.05;
    o.cost_weight = trial % 2 == 0 ? 0.0 : 2.0;
    o.allow_unknown = trial % 4 == 1;
    GlobalPlanner planner(o);
    const int s = 1 * 40 + 1, t = 28 * 40 + 38;
    g.mutable_data()[size_t(s)] = g.mutable_data()[size_t(t)] = OccupancyGrid::kFree;
    const DistanceField f2(g);
    const GlobalPath& p = planner.Plan(g, f2, g.CellCenter(1, 1), g.CellCenter(38, 28));
    const double reference = DijkstraCost(g, f2, o, s, t);
    if (!std::isfinite(reference)) {
      EXPECT_NE(p.status, PathStatus::kOk) << "trial " << trial;
      continue;
    }
    ASSERT_TRUE(p.ok()) << "trial " << trial << ": " << p.message;
    EXPECT_NEAR(p.cost, reference, 1e-9 * reference) << "trial " << trial;
    if (o.cost_weight == 0.0) { EXPECT_NEAR(p.length, p.cost, 1e-9); }
    ++compared;
  }
  EXPECT_GE(compared, 6);
}

// a corridor 0.7 m wide: passable with an inflation of 0.3 m, not with 0.4 m (clearance of its
// middle: 0.35 m)
TEST(GlobalPlanner, RespectsTheInflationRadius) {
  OccupancyGrid g = test_maps::Room(6.0, 3.0, 0.1);
  test_maps::FillRect(&g, 2.0, 0.0, 4.0, 1.15, OccupancyGrid::kOccupied);
  test_maps::FillRect(&g, 2.0, 1.85, 4.0, 3.0, OccupancyGrid::kOccupied);
  const DistanceField f(g);
  const Eigen::Vector2d a(1.025, 1.525), b(5.025, 1.525);  // cell centres
  GlobalPlanner narrow({.inflation_radius = 0.3, .cost_weight = 0.0});
  const GlobalPath& p = narrow.Plan(g, f, a, b);
  ExpectClearPath(p, f, 0.3, 0.05);
  EXPECT_NEAR(p.length, 4.0, 1e-9);
  GlobalPlanner wide({.inflation_radius = 0.4});
  const GlobalPath& q = wide.Plan(g, f, a, b);
  EXPECT_EQ(q.status, PathStatus::kNoPath);
  EXPECT_TRUE(Contains(q.message, "no path from start (")) << q.message;
  EXPECT_TRUE(Contains(q.message, "inflation radius 0.4 m")) << q.message;
  EXPECT_TRUE(q.points.empty());
}

// the clearance cost keeps the path off the walls where the room allows
TEST(GlobalPlanner, PrefersClearance) {
  const OccupancyGrid g = test_maps::Room(8.0, 4.0);
  const DistanceField f(g);
  // from near the bottom wall to near the bottom wall, 6 m apart
  const Eigen::Vector2d a(1.025, 0.725), b(7.025, 0.725);  // cell centres
  GlobalPlanner shortest({.inflation_radius = 0.4, .cost_weight = 0.0});
  GlobalPlanner clear({.inflation_radius = 0.4, .cost_weight = 3.0, .cost_decay = 3.0});
  const GlobalPath& p0 = shortest.Plan(g, f, a, b);
  ASSERT_TRUE(p0.ok());
  const double len0 = p0.length;
  double mid0 = f.Distance(p0.points[p0.points.size() / 2]);
  const GlobalPath& p1 = clear.Plan(g, f, a, b);
  ASSERT_TRUE(p1.ok());
  const double mid1 = f.Distance(p1.points[p1.points.size() / 2]);
  EXPECT_NEAR(len0, 6.0, 1e-9);
  EXPECT_NEAR(mid0, 0.55, 1e-9);  // along the wall at the start's clearance
  EXPECT_GT(mid1, mid0 + 0.3);    // away from it
  EXPECT_GT(p1.length, len0);
}

TEST(GlobalPlanner, UnknownIsLethalUnlessAllowed) {
  const std::string dir = TempDir("unknown");
  const OccupancyGrid g = test_maps::ThroughMapFile(test_maps::MakeUnknownDoor(), dir, "door");
  ASSERT_GT(g.Count().unknown, 0);
  const Eigen::Vector2d a = test_maps::kUnknownStart, b = test_maps::kUnknownGoal;
  // by default: the field of a map file counts unknown as an obstacle; the path takes the known
  // opening at the bottom
  const DistanceField lethal(g, MapFieldOptions(false));
  GlobalPlanner planner({.inflation_radius = 0.4});
  const GlobalPath& p = planner.Plan(g, lethal, a, b);
  ExpectClearPath(p, lethal, 0.4, 0.05);
  double lowest_at_wall = 10.0;
  for (const Eigen::Vector2d& q : p.points) {
    int cx = 0, cy = 0;
    ASSERT_TRUE(g.WorldToCell(q, &cx, &cy));
    EXPECT_NE(g.at(cx, cy), OccupancyGrid::kUnknown);
    if (std::abs(q.x() - 5.0) < 0.1) lowest_at_wall = std::min(lowest_at_wall, q.y());
  }
  EXPECT_LT(lowest_at_wall, 1.6);
  EXPECT_GT(p.length, 9.0);
  // allow_unknown: the field counts them free and the planner crosses them, straight through
  const DistanceField free(g, MapFieldOptions(true));
  GlobalPlanner through({.inflation_radius = 0.4, .allow_unknown = true});
  const GlobalPath& q = through.Plan(g, free, a, b);
  ASSERT_TRUE(q.ok()) << q.message;
  EXPECT_LT(q.length, 8.2);
  // the bottom opening closed: no way round by default, the doorway with allow_unknown
  const OccupancyGrid closed =
      test_maps::ThroughMapFile(test_maps::MakeUnknownDoor(false), dir, "closed");
  const GlobalPath& none = planner.Plan(closed, DistanceField(closed, MapFieldOptions(false)), a, b);
  EXPECT_EQ(none.status, PathStatus::kNoPath);
  EXPECT_TRUE(Contains(none.message, "(unknown cells lethal)")) << none.message;
  EXPECT_TRUE(through.Plan(closed, DistanceField(closed, MapFieldOptions(true)), a, b).ok());
  // a field that counts unknown as free still keeps the planner out of unknown cells unless
  // allow_unknown (they are only not inflated then)
  const GlobalPath& no_cross = planner.Plan(closed, DistanceField(closed, MapFieldOptions(true)), a, b);
  EXPECT_EQ(no_cross.status, PathStatus::kNoPath);
}

TEST(GlobalPlanner, RefusalsSayWhich) {
  OccupancyGrid g = test_maps::Room(6.0, 4.0);
  test_maps::FillRect(&g, 3.0, 2.0, 4.0, 3.0, OccupancyGrid::kUnknown);
  const DistanceField f(g, MapFieldOptions(false));
  GlobalPlanner planner({.inflation_radius = 0.4});
  const Eigen::Vector2d ok(1.0, 1.0);
  auto plan = [&](const Eigen::Vector2d& s, const Eigen::Vector2d& t) {
    return planner.Plan(g, f, s, t);
  };
  GlobalPath p = plan({-1.0, 1.0}, ok);
  EXPECT_EQ(p.status, PathStatus::kStartOutside);
  EXPECT_EQ(p.message, "start (-1, 1) is outside the map");
  p = plan(ok, {1.0, 9.0});
  EXPECT_EQ(p.status, PathStatus::kGoalOutside);
  EXPECT_EQ(p.message, "goal (1, 9) is outside the map");
  p = plan({0.1, 1.0}, ok);
  EXPECT_EQ(p.status, PathStatus::kStartBlocked);
  EXPECT_EQ(p.message, "start (0.1, 1) is inside an obstacle");
  p = plan({3.5, 2.5}, ok);
  EXPECT_EQ(p.status, PathStatus::kStartBlocked);
  EXPECT_TRUE(Contains(p.message, "start (3.5, 2.5) is in an unknown cell")) << p.message;
  p = plan(ok, {3.5, 2.5});
  EXPECT_EQ(p.status, PathStatus::kGoalBlocked);
  EXPECT_TRUE(Contains(p.message, "unknown cells are lethal unless allow_unknown")) << p.message;
  p = plan(ok, {5.6, 1.0});
  EXPECT_EQ(p.status, PathStatus::kGoalBlocked);
  EXPECT_TRUE(Contains(p.message, "goal (5.6, 1) is 0.250 m from the nearest obstacle, within "
                                  "the inflation radius 0.4 m")) << p.message;
  p = plan({std::nan(""), 1.0}, ok);
  EXPECT_EQ(p.status, PathStatus::kInvalidInput);
  const OccupancyGrid other(10, 10, 0.05);
  EXPECT_EQ(planner.Plan(other, f, ok, ok).status, PathStatus::kInvalidInput);
  EXPECT_EQ(ToString(PathStatus::kNoPath), "no path");
  EXPECT_THROW(GlobalPlanner({.inflation_radius = -0.1}), Error);
  EXPECT_THROW(GlobalPlanner({.cost_weight = std::nan("")}), Error);
}

// a robot parked 0.25 m from a wall (inside the 0.4 m band) gets out and on
TEST(GlobalPlanner, StartInTheInflatedBandEscapes) {
  const OccupancyGrid g = test_maps::Room(6.0, 4.0);
  const DistanceField f(g);
  GlobalPlanner planner({.inflation_radius = 0.4});
  const Eigen::Vector2d start(0.475, 2.0);
  ASSERT_LT(f.Distance(start), 0.4);
  const GlobalPath& p = planner.Plan(g, f, start, {5.0, 2.0});
  ASSERT_TRUE(p.ok()) << p.message;
  // clearance grows until the band is left, and stays outside it after
  bool out = false;
  for (size_t i = 1; i < p.points.size(); ++i) {
    const double c = f.Distance(p.points[i]);
    if (!out) { EXPECT_GT(c, f.Distance(p.points[i - 1]) - 1e-9); }
    out = out || c >= 0.4;
    if (out) { EXPECT_GE(c, 0.4 - 1e-9); }
  }
  EXPECT_TRUE(out);
}

TEST(GlobalPlanner, FindsTheWayThroughTheMazeAndThePillars) {
  const std::string dir = TempDir("maps");
  const OccupancyGrid maze = test_maps::ThroughMapFile(test_maps::MakeMaze(), dir, "maze");
  const DistanceField mf(maze, MapFieldOptions(false));
  GlobalPlanner planner({.inflation_radius = 0.4});
  const GlobalPath& p =
      planner.Plan(maze, mf, test_maps::kMazeStart.translation(), test_maps::kMazeGoal);
  ExpectClearPath(p, mf, 0.4, 0.05);
  // through A's gap (x > 7.6) and then B's (x < 2.4), in that order
  size_t through_a = 0, through_b = 0;
  for (size_t i = 0; i < p.points.size(); ++i) {
    if (through_a == 0 && p.points[i].y() > 2.7) through_a = i;
    if (through_b == 0 && p.points[i].y() > 5.3) through_b = i;
  }
  ASSERT_GT(through_a, 0u);
  ASSERT_GT(through_b, through_a);
  EXPECT_GT(p.points[through_a].x(), 7.6);
  EXPECT_LT(p.points[through_b].x(), 2.4);
  EXPECT_GT(p.length, 18.0);
  EXPECT_LT(p.length, 26.0);
  const OccupancyGrid pillars = test_maps::ThroughMapFile(test_maps::MakePillars(), dir, "pillars");
  const DistanceField pf(pillars, MapFieldOptions(false));
  const GlobalPath& q = planner.Plan(pillars, pf, {0.8, 2.25}, {9.3, 3.75});
  ExpectClearPath(q, pf, 0.4, 0.05);
  EXPECT_LT(q.length, std::hypot(8.5, 1.5) * 1.25);
}

// configs/maps/maze.yaml (the example of the README and docs/BENCHMARKS.md) is the test maze
TEST(GlobalPlanner, TheCommittedMazeIsTheTestMaze) {
  const std::string dir = TempDir("committed");
  EXPECT_EQ(LoadMap(std::string(G2P_SOURCE_DIR) + "/configs/maps/maze.yaml"),
            test_maps::ThroughMapFile(test_maps::MakeMaze(), dir, "maze"));
}

// a 256 x 256 room of the distance-field benchmark, corner to corner: well under the 100 ms of a
// 10 Hz cycle even in a debug build
TEST(GlobalPlanner, PlansAcrossTheBenchmarkRoom) {
  const OccupancyGrid g = MakeBenchmarkGrid(BenchMap::kRoom, 256, 256);
  const DistanceField f(g);
  GlobalPlanner planner({.inflation_radius = 0.3});
  // the first cells of 0.5 m clearance from two opposite corners
  auto clear_cell = [&](int from, int step) {
    for (int d = 0; d < 256; ++d)
      for (int i = 0; i <= d; ++i) {
        const int cx = from + step * i, cy = from + step * (d - i);
        if (g.InBounds(cx, cy) && f.AtCell(cx, cy) >= 0.5) return g.CellCenter(cx, cy);
      }
    return Eigen::Vector2d(0, 0);
  };
  const Eigen::Vector2d a = clear_cell(0, 1), b = clear_cell(255, -1);
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  const GlobalPath& p = planner.Plan(g, f, a, b);
  const double cpu_ms = 1000.0 * double(std::clock() - c0) / CLOCKS_PER_SEC;
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ExpectClearPath(p, f, 0.3, 0.05);
  std::printf("256 x 256 room: %.2f ms wall, %.2f ms CPU, %d cells expanded, path %.2f m\n", ms,
              cpu_ms, p.expanded, p.length);
  EXPECT_LT(ms, 1000.0);
}

}  // namespace
}  // namespace g2p::grid
