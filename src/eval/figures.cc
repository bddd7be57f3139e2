#include "g2p/eval/figures.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "g2p/core/error.h"
#include "g2p/eval/policies.h"

namespace g2p::eval {

Color PolicyColor(const std::string& policy) {
  for (const auto& f : PolicyFamilies())
    if (f.name == policy) return f.color;
  return Color::Rgb(40, 110, 200);
}

std::unique_ptr<Canvas> DrawBarChart(const BarChartSpec& spec, const std::vector<BarGroup>& groups) {
  const size_t ns = spec.series.size();
  Require(ns > 0, "bar chart '{}' has no series", spec.title);
  for (const auto& g : groups)
    Require(g.mean.size() == ns && g.se.size() == ns,
            "bar chart '{}': group '{}' has {} means and {} errors for {} series", spec.title,
            g.label, g.mean.size(), g.se.size(), ns);
  auto c = std::make_unique<Canvas>(spec.width, spec.height);
  // value range: from zero (or y_min) to the highest mean + se, with headroom
  double hi = spec.y_max;
  if (hi <= spec.y_min) {
    hi = spec.y_min;
    for (const auto& g : groups)
      for (size_t i = 0; i < ns; ++i)
        if (std::isfinite(g.mean[i]))
          hi = std::max(hi, g.mean[i] + (std::isfinite(g.se[i]) ? g.se[i] : 0.0));
    hi = hi <= spec.y_min ? spec.y_min + 1.0 : spec.y_min + 1.1 * (hi - spec.y_min);
  }
  const double left = 70, right = 20, top = 40, bottom = 60;
  const double pw = spec.width - left - right, ph = spec.height - top - bottom;
  auto y_px = [&](double v) { return top + ph * (1.0 - (v - spec.y_min) / (hi - spec.y_min)); };
  c->Text(left, 24, spec.title, 16, {}, true);
  // axis with ticks
  const Color axis = Color::Rgb(60, 60, 60), grid = Color::Rgb(225, 225, 225);
  const double step = std::pow(10.0, std::floor(std::log10((hi - spec.y_min) / 5.0)));
  const double tick = (hi - spec.y_min) / step > 10 ? 2 * step : step;
  for (double v = std::ceil(spec.y_min / tick) * tick; v <= hi + 1e-9; v += tick) {
    c->Line(left, y_px(v), left + pw, y_px(v), grid, 1);
    c->Text(8, y_px(v) + 4, fmt::format("{:g}", v), 11, axis);
  }
  c->Line(left, top, left, top + ph, axis, 1.2);
  c->Line(left, top + ph, left + pw, top + ph, axis, 1.2);
  c->Text(8, top - 8, spec.y_label, 11, axis);
  // bars
  const size_t ng = std::max<size_t>(1, groups.size());
  const double gw = pw / ng, bw = 0.8 * gw / ns;
  for (size_t gi = 0; gi < groups.size(); ++gi) {
    const auto& g = groups[gi];
    const double gx = left + gi * gw + 0.1 * gw;
    for (size_t i = 0; i < ns; ++i) {
      if (!std::isfinite(g.mean[i])) continue;
      const Color col = i < spec.colors.size() ? spec.colors[i] : Colormap(double(i) / ns);
      const double x = gx + i * bw, y0 = y_px(std::max(spec.y_min, 0.0)), y1 = y_px(g.mean[i]);
      c->Rect(x + 1, std::min(y0, y1), bw - 2, std::abs(y0 - y1), col);
      if (std::isfinite(g.se[i]) && g.se[i] > 0) {
        const double xm = x + bw / 2, ya = y_px(g.mean[i] - g.se[i]), yb = y_px(g.mean[i] + g.se[i]);
        c->Line(xm, ya, xm, yb, axis, 1.2);
        c->Line(xm - 4, ya, xm + 4, ya, axis, 1.2);
        c->Line(xm - 4, yb, xm + 4, yb, axis, 1.2);
      }
    }
    c->Text(gx, top + ph + 18, g.label, 12, axis);
  }
  // legend
  for (size_t i = 0; i < ns; ++i) {
    const Color col = i < spec.colors.size() ? spec.colors[i] : Colormap(double(i) / ns);
    const double x = left + i * 150, y = spec.height - 18;
    c->Rect(x, y - 10, 12, 12, col);
    c->Text(x + 18, y, spec.series[i], 12, axis);
  }
  return c;
}

void WriteBarChart(const std::string& path, const BarChartSpec& spec,
                   const std::vector<BarGroup>& groups) {
  DrawBarChart(spec, groups)->SavePng(path);
}

}  // namespace g2p::eval
