#include "g2p/grid/benchmark.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include "g2p/core/error.h"
#include "g2p/grid/distance_field.h"

namespace g2p::grid {

OccupancyGrid MakeBenchmarkGrid(BenchMap kind, int width, int height, uint64_t seed) {
  OccupancyGrid g(width, height, 0.05, {}, OccupancyGrid::kFree);
  if (kind == BenchMap::kNoise) {
    // a fixed 64-bit LCG keeps the map identical across platforms
    uint64_t state = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    for (int8_t& c : g.mutable_data()) {
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      c = (state >> 33) % 100 < 5 ? OccupancyGrid::kOccupied : OccupancyGrid::kFree;
    }
    return g;
  }
  // a room scaled to the grid: outer walls, a partition with a door, pillars and boxes
  auto box = [&](double x0, double y0, double x1, double y1) {
    for (int cy = int(y0 * height); cy < std::min(height, int(y1 * height)); ++cy) {
      for (int cx = int(x0 * width); cx < std::min(width, int(x1 * width)); ++cx) {
        g.at(cx, cy) = OccupancyGrid::kOccupied;
      }
    }
  };
  for (int cy = 0; cy < height; ++cy) {
    for (int cx = 0; cx < width; ++cx) {
      if (cx < 4 || cy < 4 || cx >= width - 4 || cy >= height - 4) g.at(cx, cy) = 100;
      for (const auto& [px, py, r] : {std::array{0.25, 0.3, 0.04}, std::array{0.7, 0.7, 0.05}}) {
        const double dx = cx - px * width, dy = cy - py * height;
        if (dx * dx + dy * dy < r * r * width * height) g.at(cx, cy) = 100;
      }
    }
  }
  box(0.48, 0.0, 0.5, 0.4);   // partition, lower part
  box(0.48, 0.55, 0.5, 1.0);  // partition, upper part (door in between)
  box(0.15, 0.7, 0.3, 0.8);   // a table
  box(0.75, 0.2, 0.8, 0.35);  // a square pillar
  return g;
}

std::vector<DistanceFieldBenchRow> BenchDistanceField(const DistanceFieldBenchOptions& options) {
  Require(options.size >= 8, "bench grid: size must be >= 8, got {}", options.size);
  Require(options.repeats >= 1, "bench grid: repeats must be >= 1, got {}", options.repeats);
  std::vector<DistanceFieldBenchRow> rows;
  for (const BenchMap kind : {BenchMap::kRoom, BenchMap::kNoise}) {
    const OccupancyGrid grid = MakeBenchmarkGrid(kind, options.size, options.size);
    DistanceField field(grid);  // warm-up: allocates the buffers
    std::vector<double> ms(options.repeats);
    for (double& t : ms) {
      const auto t0 = std::chrono::steady_clock::now();
      field.Update(grid);
      t = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    }
    std::sort(ms.begin(), ms.end());
    DistanceFieldBenchRow row;
    row.map = kind == BenchMap::kRoom ? "room" : "noise";
    row.width = row.height = options.size;
    row.median_ms = ms[ms.size() / 2];
    row.p99_ms = ms[std::min(ms.size() - 1, size_t(std::ceil(0.99 * ms.size())) - 1)];
    row.min_ms = ms.front();
    rows.push_back(row);
  }
  return rows;
}

}  // namespace g2p::grid
