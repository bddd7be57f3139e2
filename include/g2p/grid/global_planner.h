#pragma once
/// A global planner on an occupancy grid: A* over its cells (8-connected, octile heuristic) on the
/// grid inflated by the robot's radius, with a cost that prefers clearance. It gives the MPC a
/// route to follow where the MPC alone, a local method with a 3 s horizon, stalls in a local
/// minimum (a maze, a U-shaped wall, the far side of a partition).
///
/// - Traversable cells: cells whose clearance in the distance field (metres from the cell centre
///   to the nearest obstacle cell centre, DistanceField::AtCell) is >= inflation_radius, and that
///   are not unknown (-1) unless allow_unknown (Nav2's name). The field decides what an obstacle
///   is: for a map file it counts unknown cells as obstacles unless allow_unknown
///   (MapFieldOptions in map_io.h), so that unknown space is lethal *and* inflated.
/// - Step cost: the step's length (m) times 1 + cost_weight exp(-cost_decay (c - inflation)),
///   c the clearance of the cell entered: the inflation layer of Nav2's costmap decays the same
///   way from the inscribed radius. The path keeps to the middle of a corridor where that is not
///   much longer; cost_weight 0 gives the shortest path on the inflated grid.
/// - A diagonal step must not cut a corner: both cells beside it must be traversable.
/// - The octile heuristic is admissible and consistent (every step costs at least its length),
///   so the path is the cheapest; ties are broken by cell index, so plans are deterministic.
/// - A start inside the inflated band but outside obstacles (a robot parked near a wall) is
///   allowed: from it the path may cross band cells while their clearance grows, i.e. only to get
///   out. The goal must be traversable.
///
/// Frames: start, goal and the path are in the grid's parent frame (`map` for a map file).
/// Runtime outcomes are statuses (the planner may run inside a 10 Hz loop): a start or goal off
/// the grid, blocked (saying why: an obstacle, an unknown cell, the inflation radius) or no path.
/// After the first Plan on a grid of a given size, Plan allocates only the path it returns.
///
/// Usage:
///   grid::GlobalPlanner planner({.inflation_radius = 0.4});
///   const grid::GlobalPath& path = planner.Plan(map, field, start, goal);
///   if (!path.ok()) Fail("{}", path.message);

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "g2p/grid/distance_field.h"
#include "g2p/grid/occupancy_grid.h"

namespace g2p::grid {

struct GlobalPlannerOptions {
  double inflation_radius = 0.4;  // m, the clearance a traversable cell has (footprint + margin)
  double cost_weight = 3.0;       // extra cost factor at the inflation radius (0: shortest path)
  double cost_decay = 3.0;        // 1/m, how fast it falls with clearance (Nav2's cost_scaling)
  bool allow_unknown = false;     // unknown cells (-1) may be crossed

  /// Throws g2p::Error unless the radius, the weight and the decay are finite and >= 0.
  void Validate() const;
};

enum class PathStatus {
  kOk,
  kInvalidInput,  // empty grid, field of another size, or a non-finite start or goal
  kStartOutside,  // the start is off the grid
  kGoalOutside,   // the goal is off the grid
  kStartBlocked,  // the start is in an obstacle or an unknown cell (allow_unknown false)
  kGoalBlocked,   // the goal is in an obstacle, an unknown cell or within the inflation radius
  kNoPath,        // the traversable cells around the start do not reach the goal
};
std::string_view ToString(PathStatus status);

struct GlobalPath {
  PathStatus status = PathStatus::kInvalidInput;
  std::string message;                  // "" when ok; else what is wrong, with points and numbers
  std::vector<Eigen::Vector2d> points;  // start, the centres of the cells between, goal; or empty
  double length = 0.0;                  // m, along points
  double cost = 0.0;                    // the A* cost of the cells' path (m, weighted)
  int expanded = 0;                     // cells taken off the open list
  bool ok() const { return status == PathStatus::kOk; }
};

class GlobalPlanner {
 public:
  /// Throws g2p::Error on invalid options (GlobalPlannerOptions::Validate).
  explicit GlobalPlanner(const GlobalPlannerOptions& options = {});

  /// The cheapest path from `start` to `goal` on `grid` with `field` (the distance field of that
  /// grid). The result stays valid until the next Plan.
  const GlobalPath& Plan(const OccupancyGrid& grid, const DistanceField& field,
                         const Eigen::Vector2d& start, const Eigen::Vector2d& goal);

  const GlobalPlannerOptions& options() const { return options_; }

 private:
  enum Class : uint8_t { kBlocked = 0, kBand = 1, kFree = 2 };
  struct Open {
    double f;
    int cell;
  };
  Class Classify(int cell) const;
  double StepFactor(int cell) const;
  // why a start or goal cell cannot be used ("" when it can)
  std::string Blocked(int cell, bool is_goal) const;
  bool Search(int start, int goal);
  void Relax(int cell, int goal);
  void ExtractPath(int goal, const Eigen::Vector2d& p_start, const Eigen::Vector2d& p_goal);

  GlobalPlannerOptions options_;
  const OccupancyGrid* grid_ = nullptr;
  const DistanceField* field_ = nullptr;
  int width_ = 0;
  std::vector<double> g_;
  std::vector<int> parent_;
  std::vector<uint8_t> closed_;
  std::vector<Open> open_;
  std::vector<int> cells_;
  GlobalPath result_;
};

}  // namespace g2p::grid
