#include <fmt/core.h>

#include <algorithm>
#include <cmath>

#include "g2p/core/canvas.h"
#include "g2p/model/train.h"

namespace g2p::model {

void DrawTrainingCurve(const std::vector<EpochMetrics>& history, const std::string& png_path,
                       const std::string& title) {
  const int width = 720, height = 440;
  const double left = 80, right = 20, top = 48, bottom = 50;
  const double pw = width - left - right, ph = height - top - bottom;
  Canvas canvas(width, height);
  canvas.Clear(Color::Rgb(255, 255, 255));
  canvas.Text(left, 20, title.empty() ? "training curve" : "training curve: " + title, 14);

  // log-scale value range over both curves, whole decades
  double lo = 1e300, hi = -1e300;
  for (const auto& m : history)
    for (double v : {m.train_l2, m.val_l2, m.val_l2_gesture})
      if (v > 0 && std::isfinite(v)) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
  if (lo > hi) lo = 1e-4, hi = 1;
  const double d0 = std::floor(std::log10(lo)), d1 = std::max(d0 + 1, std::ceil(std::log10(hi)));
  const int max_epoch = history.empty() ? 1 : std::max(2, history.back().epoch);
  auto px = [&](double epoch) { return left + pw * (epoch - 1) / double(max_epoch - 1); };
  auto py = [&](double v) {
    const double t = (std::log10(std::max(v, 1e-300)) - d0) / (d1 - d0);
    return top + ph * (1 - std::clamp(t, 0.0, 1.0));
  };

  // axes, decade grid lines and labels
  const Color grid = Color::Rgb(220, 220, 220), axis = Color::Rgb(60, 60, 60);
  for (double d = d0; d <= d1 + 1e-9; d += 1) {
    const double y = py(std::pow(10.0, d));
    canvas.Line(left, y, left + pw, y, grid);
    canvas.Text(8, y + 4, fmt::format("1e{:g}", d), 11, axis);
  }
  const int step = std::max(1, max_epoch / 8);
  for (int e = 1; e <= max_epoch; e += step) {
    canvas.Line(px(e), top + ph, px(e), top + ph + 4, axis);
    canvas.Text(px(e) - 6, top + ph + 18, std::to_string(e), 11, axis);
  }
  canvas.RectOutline(left, top, pw, ph, axis);
  canvas.Text(left + pw / 2 - 20, height - 10, "epoch", 12, axis);
  canvas.Text(left + 4, top - 6, "L2 of the deltas (m^2, log scale)", 11, axis);

  // the two curves and the best epoch
  const Color train_color = Color::Rgb(31, 119, 180), val_color = Color::Rgb(255, 127, 14);
  const Color gesture_color = Color::Rgb(44, 160, 44);
  bool any_gesture = false;
  for (const auto& m : history) any_gesture = any_gesture || std::isfinite(m.val_l2_gesture);
  int best = -1;
  for (size_t i = 0; i < history.size(); ++i) {
    if (best < 0 || history[i].val_l2 < history[size_t(best)].val_l2) best = int(i);
    if (i == 0) continue;
    const auto& a = history[i - 1];
    const auto& b = history[i];
    canvas.Line(px(a.epoch), py(a.train_l2), px(b.epoch), py(b.train_l2), train_color, 2);
    canvas.Line(px(a.epoch), py(a.val_l2), px(b.epoch), py(b.val_l2), val_color, 2);
    if (std::isfinite(a.val_l2_gesture) && std::isfinite(b.val_l2_gesture))
      canvas.Line(px(a.epoch), py(a.val_l2_gesture), px(b.epoch), py(b.val_l2_gesture),
                  gesture_color, 1.5);
  }
  for (const auto& m : history) {
    canvas.Circle(px(m.epoch), py(m.train_l2), 2.5, train_color);
    canvas.Circle(px(m.epoch), py(m.val_l2), 2.5, val_color);
  }
  if (best >= 0) {
    const auto& m = history[size_t(best)];
    canvas.CircleOutline(px(m.epoch), py(m.val_l2), 6, Color::Rgb(200, 0, 0), 1.5);
    canvas.Text(left + pw - 230, top + 52,
                fmt::format("best val {:.4g} (epoch {})", m.val_l2, m.epoch), 11,
                Color::Rgb(200, 0, 0));
  }
  // legend
  canvas.Line(left + pw - 230, top + 16, left + pw - 205, top + 16, train_color, 2);
  canvas.Text(left + pw - 200, top + 20, "train L2 (mean over the epoch)", 11, axis);
  canvas.Line(left + pw - 230, top + 34, left + pw - 205, top + 34, val_color, 2);
  canvas.Text(left + pw - 200, top + 38, "validation L2", 11, axis);
  if (any_gesture) {
    canvas.Line(left + pw - 230, top + 70, left + pw - 205, top + 70, gesture_color, 1.5);
    canvas.Text(left + pw - 200, top + 74, "validation L2, gesture phase", 11, axis);
  }
  canvas.SavePng(png_path);
}

}  // namespace g2p::model
