#include "g2p/grid/global_planner.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "g2p/core/error.h"

namespace g2p::grid {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSqrt2 = 1.4142135623730951;

struct Step {
  int dx, dy;
  double length;  // in cells
};
constexpr Step kSteps[8] = {{1, 0, 1.0},     {-1, 0, 1.0},     {0, 1, 1.0},      {0, -1, 1.0},
                            {1, 1, kSqrt2},  {1, -1, kSqrt2},  {-1, 1, kSqrt2},  {-1, -1, kSqrt2}};

// octile distance between cells, in cells
double Octile(int ax, int ay, int bx, int by) {
  const int dx = std::abs(ax - bx), dy = std::abs(ay - by);
  return std::max(dx, dy) + (kSqrt2 - 1.0) * std::min(dx, dy);
}

// the open list is a binary min-heap on f; ties go to the lower cell index (deterministic)
bool Later(const auto& a, const auto& b) { return a.f > b.f || (a.f == b.f && a.cell > b.cell); }

std::string Point(const Eigen::Vector2d& p) { return fmt::format("({:.3g}, {:.3g})", p.x(), p.y()); }

}  // namespace

void GlobalPlannerOptions::Validate() const {
  Require(std::isfinite(inflation_radius) && inflation_radius >= 0.0,
          "global planner: inflation radius must be finite and >= 0, got {}", inflation_radius);
  Require(std::isfinite(cost_weight) && cost_weight >= 0.0,
          "global planner: cost weight must be finite and >= 0, got {}", cost_weight);
  Require(std::isfinite(cost_decay) && cost_decay >= 0.0,
          "global planner: cost decay must be finite and >= 0, got {}", cost_decay);
}

std::string_view ToString(PathStatus status) {
  switch (status) {
    case PathStatus::kOk:
      return "ok";
    case PathStatus::kInvalidInput:
      return "invalid input";
    case PathStatus::kStartOutside:
      return "start outside the map";
    case PathStatus::kGoalOutside:
      return "goal outside the map";
    case PathStatus::kStartBlocked:
      return "start blocked";
    case PathStatus::kGoalBlocked:
      return "goal blocked";
    case PathStatus::kNoPath:
      return "no path";
  }
  return "?";
}

GlobalPlanner::GlobalPlanner(const GlobalPlannerOptions& options) : options_(options) {
  options_.Validate();
}

GlobalPlanner::Class GlobalPlanner::Classify(int cell) const {
  if (!options_.allow_unknown && grid_->data()[size_t(cell)] == OccupancyGrid::kUnknown)
    return kBlocked;
  const double clearance = field_->values()[size_t(cell)];
  if (!(clearance > 0.0)) return kBlocked;
  return clearance >= options_.inflation_radius ? kFree : kBand;
}

double GlobalPlanner::StepFactor(int cell) const {
  if (options_.cost_weight == 0.0) return 1.0;
  const double excess = field_->values()[size_t(cell)] - options_.inflation_radius;
  return 1.0 + options_.cost_weight * std::exp(-options_.cost_decay * excess);
}

std::string GlobalPlanner::Blocked(int cell, bool is_goal) const {
  if (!options_.allow_unknown && grid_->data()[size_t(cell)] == OccupancyGrid::kUnknown)
    return "is in an unknown cell (unknown cells are lethal unless allow_unknown)";
  const double clearance = field_->values()[size_t(cell)];
  if (!(clearance > 0.0)) {
    return clearance < 0.0 || grid_->data()[size_t(cell)] != OccupancyGrid::kUnknown
               ? "is inside an obstacle"
               : "is inside an obstacle (the distance field counts unknown cells as obstacles)";
  }
  if (is_goal && clearance < options_.inflation_radius) {
    return fmt::format("is {:.3f} m from the nearest obstacle, within the inflation radius {} m",
                       clearance, options_.inflation_radius);
  }
  return "";
}

void GlobalPlanner::Relax(int cell, int goal) {
  const int cx = cell % width_, cy = cell / width_;
  const int gx = goal % width_, gy = goal / width_;
  const Class from = Classify(cell);
  // a step from a traversable cell needs traversable cells; one from the start's band (the only
  // band cells ever reached) may go to a band cell of more clearance, or out of the band
  const Class need = from == kFree ? kFree : kBand;
  const double res = grid_->resolution();
  for (const Step& s : kSteps) {
    const int nx = cx + s.dx, ny = cy + s.dy;
    if (!grid_->InBounds(nx, ny)) continue;
    const int next = ny * width_ + nx;
    if (closed_[size_t(next)]) continue;
    const Class to = Classify(next);
    if (to < need) continue;
    if (to == kBand && !(field_->values()[size_t(next)] > field_->values()[size_t(cell)])) continue;
    if (s.dx != 0 && s.dy != 0 &&
        (Classify(cy * width_ + nx) < need || Classify(ny * width_ + cx) < need))
      continue;
    const double g = g_[size_t(cell)] + res * s.length * StepFactor(next);
    if (!(g < g_[size_t(next)])) continue;
    g_[size_t(next)] = g;
    parent_[size_t(next)] = cell;
    open_.push_back({g + res * Octile(nx, ny, gx, gy), next});
    std::push_heap(open_.begin(), open_.end(), Later<Open, Open>);
  }
}

bool GlobalPlanner::Search(int start, int goal) {
  const size_t n = grid_->size();
  g_.assign(n, kInf);
  parent_.assign(n, -1);
  closed_.assign(n, 0);
  open_.clear();
  g_[size_t(start)] = 0.0;
  open_.push_back({0.0, start});
  while (!open_.empty()) {
    std::pop_heap(open_.begin(), open_.end(), Later<Open, Open>);
    const int cell = open_.back().cell;
    open_.pop_back();
    if (closed_[size_t(cell)]) continue;  // a stale entry: the cell was reached cheaper
    closed_[size_t(cell)] = 1;
    ++result_.expanded;
    if (cell == goal) return true;
    Relax(cell, goal);
  }
  return false;
}

void GlobalPlanner::ExtractPath(int goal, const Eigen::Vector2d& p_start,
                                const Eigen::Vector2d& p_goal) {
  cells_.clear();
  for (int c = goal; c != -1; c = parent_[size_t(c)]) cells_.push_back(c);
  std::reverse(cells_.begin(), cells_.end());
  // the exact start and goal replace the centres of their cells
  result_.points.clear();
  result_.points.reserve(cells_.size() + 1);
  result_.points.push_back(p_start);
  for (size_t i = 1; i + 1 < cells_.size(); ++i)
    result_.points.push_back(grid_->CellCenter(cells_[i] % width_, cells_[i] / width_));
  result_.points.push_back(p_goal);
  result_.cost = g_[size_t(goal)];
  result_.length = 0.0;
  for (size_t i = 1; i < result_.points.size(); ++i)
    result_.length += (result_.points[i] - result_.points[i - 1]).norm();
}

const GlobalPath& GlobalPlanner::Plan(const OccupancyGrid& grid, const DistanceField& field,
                                      const Eigen::Vector2d& start, const Eigen::Vector2d& goal) {
  result_ = GlobalPath();
  auto fail = [this](PathStatus status, std::string message) -> const GlobalPath& {
    result_.status = status;
    result_.message = std::move(message);
    return result_;
  };
  if (grid.empty() || field.width() != grid.width() || field.height() != grid.height())
    return fail(PathStatus::kInvalidInput,
                fmt::format("global planner: the distance field ({} x {}) is not of the grid "
                            "({} x {})", field.width(), field.height(), grid.width(), grid.height()));
  if (!start.allFinite() || !goal.allFinite())
    return fail(PathStatus::kInvalidInput, "global planner: start and goal must be finite");
  grid_ = &grid;
  field_ = &field;
  width_ = grid.width();
  int sx = 0, sy = 0, gx = 0, gy = 0;
  if (!grid.WorldToCell(start, &sx, &sy))
    return fail(PathStatus::kStartOutside, fmt::format("start {} is outside the map", Point(start)));
  if (!grid.WorldToCell(goal, &gx, &gy))
    return fail(PathStatus::kGoalOutside, fmt::format("goal {} is outside the map", Point(goal)));
  const int s = sy * width_ + sx, g = gy * width_ + gx;
  if (const std::string why = Blocked(s, false); !why.empty())
    return fail(PathStatus::kStartBlocked, fmt::format("start {} {}", Point(start), why));
  if (const std::string why = Blocked(g, true); !why.empty())
    return fail(PathStatus::kGoalBlocked, fmt::format("goal {} {}", Point(goal), why));
  if (!Search(s, g)) {
    return fail(PathStatus::kNoPath,
                fmt::format("no path from start {} to goal {}: the {} cells the start reaches "
                            "with inflation radius {} m{} do not include the goal",
                            Point(start), Point(goal), result_.expanded, options_.inflation_radius,
                            options_.allow_unknown ? "" : " (unknown cells lethal)"));
  }
  ExtractPath(g, start, goal);
  result_.status = PathStatus::kOk;
  return result_;
}

}  // namespace g2p::grid
