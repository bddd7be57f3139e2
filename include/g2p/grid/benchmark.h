#pragma once
/// Speed of the distance field on synthetic maps (shared by `gesture2path bench grid` and
/// bench/grid_bench.cc so that both time the same maps).

#include <cstdint>
#include <string>
#include <vector>

#include "g2p/grid/occupancy_grid.h"

namespace g2p::grid {

enum class BenchMap {
  kRoom,   // walls 4 cells thick, a partition with a door, round and square pillars, boxes
  kNoise,  // each cell occupied with probability 0.05 (worst case for the row envelopes)
};

/// A `width` x `height` grid at 0.05 m of the given kind; `seed` only matters for kNoise.
OccupancyGrid MakeBenchmarkGrid(BenchMap kind, int width, int height, uint64_t seed = 1);

struct DistanceFieldBenchOptions {
  int size = 256;     // cells per side
  int repeats = 300;  // timed DistanceField::Update calls per map (after one warm-up)
};

struct DistanceFieldBenchRow {
  std::string map;  // "room" or "noise"
  int width = 0, height = 0;
  double median_ms = 0, p99_ms = 0, min_ms = 0;
};

/// Times DistanceField::Update on each BenchMap of `options.size`^2 cells.
std::vector<DistanceFieldBenchRow> BenchDistanceField(const DistanceFieldBenchOptions& options);

}  // namespace g2p::grid
