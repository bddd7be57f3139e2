// `gesture2path map info|render` and `gesture2path bench grid`.

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.h"
#include "g2p/core/canvas.h"
#include "g2p/grid/benchmark.h"
#include "g2p/grid/distance_field.h"
#include "g2p/grid/map_io.h"
#include "g2p/grid/render.h"

namespace g2p::apps {

namespace {

const char* ModeName(grid::MapMode m) {
  switch (m) {
    case grid::MapMode::kTrinary:
      return "trinary";
    case grid::MapMode::kScale:
      return "scale";
    case grid::MapMode::kRaw:
      return "raw";
  }
  return "?";
}

void PrintMapInfo(const std::string& path) {
  grid::MapMetadata meta;
  const grid::OccupancyGrid g = grid::LoadMap(path, &meta);
  const grid::DistanceField field(g, grid::MapFieldOptions());
  const auto c = g.Count();
  const double n = double(g.size());
  const double clearance = *std::max_element(field.values().begin(), field.values().end());
  std::printf("map:         %s\n", path.c_str());
  std::printf("image:       %s (mode %s, negate %d, occupied_thresh %g, free_thresh %g)\n",
              meta.image.c_str(), ModeName(meta.mode), meta.negate ? 1 : 0, meta.occupied_thresh,
              meta.free_thresh);
  std::printf("size:        %d x %d cells = %g x %g m\n", g.width(), g.height(),
              g.width() * g.resolution(), g.height() * g.resolution());
  std::printf("resolution:  %g m/cell\n", g.resolution());
  std::printf("origin:      [%g, %g, %g]\n", g.origin().x, g.origin().y, g.origin().theta);
  std::printf("free:        %lld (%.1f%%)\n", (long long)c.free, 100.0 * c.free / n);
  std::printf("occupied:    %lld (%.1f%%)\n", (long long)c.occupied, 100.0 * c.occupied / n);
  std::printf("unknown:     %lld (%.1f%%)\n", (long long)c.unknown, 100.0 * c.unknown / n);
  if (c.other > 0) {
    std::printf("other:       %lld (%.1f%%, values 1..64)\n", (long long)c.other,
                100.0 * c.other / n);
  }
  std::printf(
      "clearance:   %.3f m at most (signed distance field, unknown cells lethal, max_distance %g "
      "m)\n",
      clearance, field.options().max_distance);
}

}  // namespace

void AddGridCommands(CLI::App& app, CLI::App& bench) {
  CLI::App* map = app.add_subcommand("map", "ROS map_server maps (YAML + PGM)");
  map->require_subcommand(1);
  {
    auto cmd = map->add_subcommand(
        "info", "print a map's size, resolution, origin and free/occupied/unknown counts");
    auto path = std::make_shared<std::string>();
    cmd->add_option("map", *path, "map_server YAML file")->required();
    cmd->callback([=] { PrintMapInfo(*path); });
  }
  {
    auto cmd = map->add_subcommand(
        "render", "draw a map with its signed distance field (colour map, contours, scale bar)");
    auto path = std::make_shared<std::string>();
    auto out = std::make_shared<std::string>();
    auto opts = std::make_shared<grid::MapRenderOptions>();
    auto allow_unknown = std::make_shared<bool>(false);
    auto unknown_occupied = std::make_shared<bool>(false);
    cmd->add_option("map", *path, "map_server YAML file")->required();
    cmd->add_option("--out,-o", *out, "PNG to write")->required();
    cmd->add_option("--size", opts->map_size_px, "pixels along the map's longer side (16-8192)")
        ->check(CLI::Range(16, 8192))
        ->capture_default_str();
    cmd->add_option("--max-distance", opts->max_distance,
                    "clearance (m) at which the colour map saturates")
        ->capture_default_str();
    cmd->add_option("--contour", opts->contour_step, "metres between contour lines (0: none)")
        ->capture_default_str();
    cmd->add_flag("--allow-unknown", *allow_unknown,
                  "count unknown cells free in the distance field (default: lethal obstacles)");
    cmd->add_flag("--unknown-is-occupied", *unknown_occupied,
                  "unknown cells are obstacles: the default now (kept for old scripts)");
    cmd->callback([=] {
      const grid::OccupancyGrid g = grid::LoadMap(*path);
      const grid::DistanceField field(g, grid::MapFieldOptions(*allow_unknown));
      grid::MapRenderOptions o = *opts;
      o.title = fmt::format("{}  ({} x {} cells, {:g} m/cell)",
                            std::filesystem::path(*path).filename().string(), g.width(), g.height(),
                            g.resolution());
      WritePng(*out, grid::RenderMap(g, field, o));
      std::printf("wrote %s\n", out->c_str());
    });
  }
  {
    auto cmd = bench.add_subcommand(
        "grid", "time DistanceField::Update on a synthetic room and on 5% noise");
    auto opts = std::make_shared<grid::DistanceFieldBenchOptions>();
    auto json = std::make_shared<bool>(false);
    cmd->add_option("--size", opts->size, "cells per side")->capture_default_str();
    cmd->add_option("--repeats", opts->repeats, "timed updates per map")->capture_default_str();
    cmd->add_flag("--json", *json, "print JSON");
    cmd->callback([=] {
      const auto rows = grid::BenchDistanceField(*opts);
      if (*json) {
        nlohmann::json j = nlohmann::json::array();
        for (const auto& r : rows) {
          j.push_back({{"benchmark", "distance_field_update"},
                       {"map", r.map},
                       {"width", r.width},
                       {"height", r.height},
                       {"repeats", opts->repeats},
                       {"median_ms", r.median_ms},
                       {"p99_ms", r.p99_ms},
                       {"min_ms", r.min_ms}});
        }
        std::printf("%s\n", j.dump(2).c_str());
      } else {
        for (const auto& r : rows) {
          std::printf("distance field %dx%d %-6s median %.3f ms  p99 %.3f ms  min %.3f ms\n",
                      r.width, r.height, r.map.c_str(), r.median_ms, r.p99_ms, r.min_ms);
        }
      }
    });
  }
}

}  // namespace g2p::apps
