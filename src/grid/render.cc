#include "g2p/grid/render.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "g2p/core/error.h"

namespace g2p::grid {
namespace {

// 1, 2 or 5 times a power of ten, at least `x`
double NiceStep(double x) {
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * p >= x) return m * p;
  }
  return 10.0 * p;
}

// 1, 2 or 5 times a power of ten, at most `x`
double NiceFloor(double x) {
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  for (const double m : {5.0, 2.0, 1.0}) {
    if (m * p <= x) return m * p;
  }
  return p;
}

std::string Metres(double v) {
  std::string s = fmt::format("{:.2f}", v);
  // trim trailing zeros ("2.50" -> "2.5", "3.00" -> "3")
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

// the map raster: iw x ih pixels, px_per_cell pixels per grid cell
struct Raster {
  int iw = 0, ih = 0;
  double px_per_cell = 0;
};

// samples the field at every pixel centre (grid frame), row 0 at the top: the distance `d` and
// the class `cls` (0 free, 1 obstacle, 2 unknown) of each pixel
void SampleField(const OccupancyGrid& grid, const DistanceField& field, const Raster& r,
                 std::vector<double>* d, std::vector<int8_t>* cls) {
  const int w = grid.width(), h = grid.height();
  const int iw = r.iw, ih = r.ih;
  const double px_per_cell = r.px_per_cell;
  const DistanceFieldOptions& fo = field.options();
  auto IsObstacle = [&fo](int8_t v) {
    return v >= fo.occupied_threshold || (fo.unknown_is_occupied && v == OccupancyGrid::kUnknown);
  };
  d->resize(size_t(iw) * ih);
  cls->resize(size_t(iw) * ih);
  for (int py = 0; py < ih; ++py) {
    for (int px = 0; px < iw; ++px) {
      const Eigen::Vector2d g((px + 0.5) / px_per_cell, (ih - py - 0.5) / px_per_cell);
      const Eigen::Vector2d p = grid.GridToWorld(g);
      const size_t i = size_t(py) * iw + px;
      (*d)[i] = field.Distance(p);
      const int cx = std::clamp(int(g.x()), 0, w - 1), cy = std::clamp(int(g.y()), 0, h - 1);
      const int8_t v = grid.at(cx, cy);
      (*cls)[i] = IsObstacle(v) ? 1 : (v == OccupancyGrid::kUnknown ? 2 : 0);
    }
  }
}

// the colour of pixel i: obstacles dark, unknown light grey, free by clearance; contours where
// the level index floor(d / step) changes between neighbouring pixels
Color PixelColour(const std::vector<double>& d, const std::vector<int8_t>& cls, int iw, int ih,
                  int px, int py, const MapRenderOptions& options) {
  const double step = options.contour_step;
  auto level = [&](size_t i) { return int(std::floor(d[i] / step)); };
  const size_t i = size_t(py) * iw + px;
  if (cls[i] == 1) return Color::Rgb(35, 35, 40);
  if (cls[i] == 2) return Color::Rgb(200, 200, 200);
  Color c = Colormap(std::clamp(d[i], 0.0, options.max_distance) / options.max_distance);
  // both pixels free and below saturation, so that no line is drawn at max_distance
  auto crosses = [&](size_t j) {
    return cls[j] == 0 && d[j] < options.max_distance && level(j) != level(i);
  };
  const bool contour = step > 0.0 && d[i] > 0.0 && d[i] < options.max_distance &&
                       ((px + 1 < iw && crosses(i + 1)) || (py + 1 < ih && crosses(i + iw)));
  if (contour) c = {0.5 * c.r + 0.5, 0.5 * c.g + 0.5, 0.5 * c.b + 0.5, 1.0};
  return c;
}

// the coloured map raster
Image ColourRaster(const std::vector<double>& d, const std::vector<int8_t>& cls, const Raster& r,
                   const MapRenderOptions& options) {
  Image img(r.iw, r.ih, 3);
  for (int py = 0; py < r.ih; ++py) {
    for (int px = 0; px < r.iw; ++px) {
      const Color c = PixelColour(d, cls, r.iw, r.ih, px, py, options);
      uint8_t* out = img.at(px, py);
      out[0] = uint8_t(std::lround(255 * std::clamp(c.r, 0.0, 1.0)));
      out[1] = uint8_t(std::lround(255 * std::clamp(c.g, 0.0, 1.0)));
      out[2] = uint8_t(std::lround(255 * std::clamp(c.b, 0.0, 1.0)));
    }
  }
  return img;
}

// where the map raster lies on the canvas, and its scale
struct Placement {
  int left = 0, top = 0, iw = 0, ih = 0;
  double px_per_m = 0;
};

// axis ticks in parent-frame metres (grid-frame metres when the origin is rotated)
void DrawAxes(const OccupancyGrid& grid, const Placement& at, Canvas* canvas) {
  const int left = at.left, top = at.top, iw = at.iw, ih = at.ih;
  const double px_per_m = at.px_per_m, res = grid.resolution();
  const int w = grid.width(), h = grid.height();
  const bool rotated = std::abs(grid.origin().theta) > 1e-12;
  const double ox = rotated ? 0.0 : grid.origin().x, oy = rotated ? 0.0 : grid.origin().y;
  const double tick = NiceStep(70.0 / px_per_m);
  const Color ink = Color::Rgb(30, 30, 30);
  for (double x = std::ceil(ox / tick) * tick; x <= ox + w * res + 1e-9; x += tick) {
    const double px = left + (x - ox) * px_per_m;
    canvas->Line(px, top + ih, px, top + ih + 5, ink);
    canvas->Text(px - 8, top + ih + 18, Metres(x), 11, ink);
  }
  for (double y = std::ceil(oy / tick) * tick; y <= oy + h * res + 1e-9; y += tick) {
    const double py = top + ih - (y - oy) * px_per_m;
    canvas->Line(left - 5, py, left, py, ink);
    canvas->Text(4, py + 4, Metres(y), 11, ink);
  }
  canvas->Text(left + iw - 90, top + ih + 34, rotated ? "x (grid frame), m" : "x, m", 11, ink);
  canvas->Text(4, top - 14, rotated ? "y (grid frame), m" : "y, m", 11, ink);
}

// scale bar: a round length near a fifth of the map width
void DrawScaleBar(const OccupancyGrid& grid, const Placement& at, Canvas* canvas) {
  const Color ink = Color::Rgb(30, 30, 30);
  const double bar_m = NiceFloor(0.25 * grid.width() * grid.resolution());
  const double bar_px = bar_m * at.px_per_m;
  const double by = at.top + at.ih + 52;
  canvas->Rect(at.left, by - 4, bar_px, 8, ink);
  canvas->Rect(at.left + bar_px / 2, by - 3, bar_px / 2 - 1, 6, Color::Rgb(255, 255, 255));
  canvas->Text(at.left + bar_px + 8, by + 4, Metres(bar_m) + " m", 12, ink);
}

// colour bar for the clearance, with the occupied and unknown swatches below it
void DrawColourBar(const Placement& at, const MapRenderOptions& options, Canvas* canvas) {
  const Color ink = Color::Rgb(30, 30, 30);
  const double cbx = at.left + at.iw + 24, cbw = 18, cbh = std::min(240.0, double(at.ih));
  const double cby = at.top;
  for (int k = 0; k < int(cbh); ++k) {
    const double t = 1.0 - (k + 0.5) / cbh;
    canvas->Rect(cbx, cby + k, cbw, 1.0, Colormap(t));
  }
  canvas->RectOutline(cbx, cby, cbw, cbh, ink);
  for (const double t : {0.0, 0.5, 1.0}) {
    const double py = cby + (1.0 - t) * cbh;
    canvas->Line(cbx + cbw, py, cbx + cbw + 4, py, ink);
    canvas->Text(cbx + cbw + 7, py + 4, Metres(t * options.max_distance) + " m", 11, ink);
  }
  canvas->Text(cbx - 6, cby - 8, "clearance", 11, ink);
  canvas->Rect(cbx, cby + cbh + 30, cbw, 12, Color::Rgb(35, 35, 40));
  canvas->Text(cbx + cbw + 7, cby + cbh + 40, "occupied", 11, ink);
  canvas->Rect(cbx, cby + cbh + 48, cbw, 12, Color::Rgb(200, 200, 200));
  canvas->Text(cbx + cbw + 7, cby + cbh + 58, "unknown", 11, ink);
}

}  // namespace

Image RenderMap(const OccupancyGrid& grid, const DistanceField& field,
                const MapRenderOptions& options) {
  Require(!grid.empty(), "RenderMap: the occupancy grid is empty");
  Require(field.width() == grid.width() && field.height() == grid.height(),
          "RenderMap: distance field is {} x {} but the grid is {} x {}", field.width(),
          field.height(), grid.width(), grid.height());
  Require(options.max_distance > 0.0, "RenderMap: max_distance must be > 0");
  const int w = grid.width(), h = grid.height();
  const double res = grid.resolution();

  // raster size: the longer side gets map_size_px pixels
  Raster r;
  r.px_per_cell = double(std::max(options.map_size_px, 16)) / std::max(w, h);
  r.iw = std::max(1, int(std::lround(w * r.px_per_cell)));
  r.ih = std::max(1, int(std::lround(h * r.px_per_cell)));
  const double px_per_m = r.px_per_cell / res;
  std::vector<double> d;
  std::vector<int8_t> cls;
  SampleField(grid, field, r, &d, &cls);
  const Image img = ColourRaster(d, cls, r, options);

  // layout: title on top, ticks left and below, colour bar right, scale bar at the bottom
  const int iw = r.iw, ih = r.ih;
  const int left = 56, top = options.title.empty() ? 30 : 54, right = 110, bottom = 70;
  const int title_px = int(options.title.size()) * 9 + left + 10;
  Canvas canvas(std::max(left + iw + right, title_px), std::max(top + ih + bottom, top + 330));
  canvas.Clear(Color::Rgb(255, 255, 255));
  if (!options.title.empty()) canvas.Text(left, 26, options.title, 15, {}, true);
  canvas.DrawImage(img, left, top, iw, ih);
  canvas.RectOutline(left, top, iw, ih, Color::Rgb(0, 0, 0), 1.0);
  const Placement at{left, top, iw, ih, px_per_m};
  DrawAxes(grid, at, &canvas);
  DrawScaleBar(grid, at, &canvas);
  DrawColourBar(at, options, &canvas);
  return canvas.ToImage();
}

}  // namespace g2p::grid
