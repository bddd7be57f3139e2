#include "g2p/mpc/reference/scenes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "g2p/core/rng.h"

namespace g2p::mpc::reference {

double Obstacle::Distance(const Eigen::Vector2d& p) const {
  if (radius > 0.0) return (p - center).norm() - radius;
  // box: outside distance plus (negative) inside depth
  const Eigen::Vector2d q = (p - center).cwiseAbs() - half_extents;
  return q.cwiseMax(0.0).norm() + std::min(std::max(q.x(), q.y()), 0.0);
}

double Scene::Clearance(const Eigen::Vector2d& p) const {
  double d = std::min({p.x(), width - p.x(), p.y(), height - p.y()});
  for (const Obstacle& o : obstacles) d = std::min(d, o.Distance(p));
  return d;
}

double Scene::FootprintClearance(const Footprint& footprint, const State& x) const {
  const Pose2 X(x[0], x[1], x[2]);
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < footprint.count; ++i)
    best = std::min(best, Clearance(X.TransformPoint(footprint.centers[i])) - footprint.radius);
  return best;
}

Scene MakeRoom(double width, double height, std::vector<Obstacle> obstacles, double resolution) {
  Scene scene;
  scene.width = width;
  scene.height = height;
  scene.obstacles = std::move(obstacles);
  const int nx = int(std::ceil((width + 2 * scene.wall) / resolution));
  const int ny = int(std::ceil((height + 2 * scene.wall) / resolution));
  scene.grid = grid::OccupancyGrid(nx, ny, resolution, Pose2(-scene.wall, -scene.wall, 0.0),
                                   grid::OccupancyGrid::kFree);
  // a cell is occupied when its centre is in a wall or an obstacle
  for (int cy = 0; cy < ny; ++cy)
    for (int cx = 0; cx < nx; ++cx)
      if (scene.Clearance(scene.grid.CellCenter(cx, cy)) < 0.0)
        scene.grid.at(cx, cy) = grid::OccupancyGrid::kOccupied;
  return scene;
}

Scene MakeRandomScene(uint64_t seed, int index, double resolution) {
  Rng rng = Rng::Stream(seed, "mpc_scene", uint64_t(index));
  const double width = rng.Uniform(8.0, 12.0), height = rng.Uniform(6.0, 9.0);
  // start near the left wall, goal 3-8 m away inside the room
  Pose2 start;
  Eigen::Vector2d goal;
  while (true) {
    start = Pose2(rng.Uniform(0.8, 2.5), rng.Uniform(0.8, height - 0.8),
                  rng.Uniform(-std::numbers::pi, std::numbers::pi));
    const double dist = rng.Uniform(3.0, 8.0), angle = rng.Uniform(-1.2, 1.2);
    goal = start.translation() + dist * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    if (goal.x() > 0.8 && goal.x() < width - 0.8 && goal.y() > 0.8 && goal.y() < height - 0.8)
      break;
  }
  // 1-5 obstacles near the straight line, clear of start and goal
  const int count = int(rng.UniformInt(1, 5));
  std::vector<Obstacle> obstacles;
  const Eigen::Vector2d dir = (goal - start.translation()).normalized();
  const Eigen::Vector2d normal(-dir.y(), dir.x());
  int attempts = 0;
  while (int(obstacles.size()) < count && attempts++ < 1000) {
    Obstacle o;
    const double along = rng.Uniform(0.25, 0.75) * (goal - start.translation()).norm();
    o.center = start.translation() + along * dir + rng.Normal(0.0, 0.6) * normal;
    if (rng.Bernoulli(0.5))
      o.radius = rng.Uniform(0.2, 0.5);
    else
      o.half_extents = {rng.Uniform(0.15, 0.5), rng.Uniform(0.15, 0.5)};
    if (o.Distance(start.translation()) < 0.9 || o.Distance(goal) < 0.9) continue;
    const Eigen::Vector2d c = o.center;
    if (c.x() < 0.5 || c.x() > width - 0.5 || c.y() < 0.5 || c.y() > height - 0.5) continue;
    obstacles.push_back(o);
  }
  Scene scene = MakeRoom(width, height, std::move(obstacles), resolution);
  scene.start = start;
  scene.goal = goal;
  return scene;
}

Scene MakePersonScene(double resolution) {
  Obstacle person;
  person.center = {5.0, 4.0};
  person.radius = 0.3;
  Scene scene = MakeRoom(10.0, 8.0, {person}, resolution);
  scene.start = Pose2(1.0, 4.0, 0.0);
  scene.goal = {9.0, 4.0};
  return scene;
}

}  // namespace g2p::mpc::reference
