#include "g2p/mpc/plot.h"

#include <algorithm>

#include "g2p/core/canvas.h"
#include "g2p/core/error.h"

namespace g2p::mpc {

void WritePlanFigure(const std::string& path, const grid::OccupancyGrid& grid,
                     const grid::DistanceField& field, const Footprint& footprint,
                     const PlanFigure& figure) {
  Require(!grid.empty(), "WritePlanFigure: empty grid");
  const int w = grid.width(), h = grid.height();
  // two images of the grid, row 0 at the top (highest y)
  Image occupancy(w, h, 3), distance(w, h, 3);
  for (int cy = 0; cy < h; ++cy)
    for (int cx = 0; cx < w; ++cx) {
      const int8_t v = grid.at(cx, cy);
      const uint8_t g = v < 0 ? 200 : v >= 65 ? 30 : 250;
      uint8_t* o = occupancy.at(cx, h - 1 - cy);
      o[0] = o[1] = o[2] = g;
      const double d = field.AtCell(cx, cy);
      const Color c = d <= 0 ? Color{0.1, 0.1, 0.1} : Colormap(std::min(d / figure.max_distance, 1.0));
      uint8_t* p = distance.at(cx, h - 1 - cy);
      p[0] = uint8_t(255 * c.r);
      p[1] = uint8_t(255 * c.g);
      p[2] = uint8_t(255 * c.b);
    }
  const Eigen::Vector2d lo = grid.GridToWorld({0.0, 0.0}), hi = grid.GridToWorld({double(w), double(h)});
  const double x0 = std::min(lo.x(), hi.x()), x1 = std::max(lo.x(), hi.x());
  const double y0 = std::min(lo.y(), hi.y()), y1 = std::max(lo.y(), hi.y());
  Require(figure.panel_px >= 100 && figure.panel_px <= 4000,
          "WritePlanFigure: panel_px must be in 100..4000, got {}", figure.panel_px);
  const int panel = figure.panel_px, top = 40;
  const double aspect = (y1 - y0) / (x1 - x0);
  Canvas canvas(2 * panel + 30, int(panel * aspect) + top + 40);
  canvas.Clear({1, 1, 1});
  if (!figure.title.empty()) canvas.Text(10, 24, figure.title, 16, {}, true);
  std::vector<Eigen::Vector2d> line;
  for (const Pose2& p : figure.path) line.push_back(p.translation());
  for (int k = 0; k < 2; ++k) {
    canvas.SetView(x0, y0, x1, y1, 10 + k * (panel + 10), top, panel, panel * aspect);
    canvas.WorldImage(k == 0 ? occupancy : distance, x0, y0, x1, y1);
    // footprints along the path, then the path, start and goal
    for (size_t i = 0; i < figure.path.size(); i += std::max(1, figure.footprint_every))
      for (int c = 0; c < footprint.count; ++c)
        canvas.WorldCircleOutline(figure.path[i].TransformPoint(footprint.centers[c]),
                                  footprint.radius, Color::Rgb(255, 140, 0, 0.7), 1.0);
    if (!figure.global_path.empty())
      canvas.WorldPolyline(figure.global_path, Color::Rgb(30, 90, 255, 0.85), 1.5);
    canvas.WorldPolyline(line, Color::Rgb(220, 20, 60), 2.5);
    if (!figure.path.empty()) {
      const Pose2& s = figure.path.front();
      canvas.WorldCircle(s.translation(), 0.12, Color::Rgb(30, 144, 255));
      canvas.WorldArrow(s.translation(), s.TransformPoint({0.5, 0.0}), Color::Rgb(30, 144, 255),
                        2.5);
    }
    canvas.WorldCircle(figure.goal, 0.12, Color::Rgb(50, 205, 50));
    canvas.WorldCircleOutline(figure.goal, 0.2, Color::Rgb(0, 100, 0), 1.5);
    canvas.Text(10 + k * (panel + 10), top + panel * aspect + 25,
                k == 0 ? (figure.global_path.empty()
                              ? "occupancy map + closed-loop path (footprint every 1 s)"
                              : "map + global path (blue) + closed loop (red, footprint 1 s)")
                       : "signed distance field (0 .. 2 m) + path",
                13);
  }
  canvas.SavePng(path);
}

}  // namespace g2p::mpc
