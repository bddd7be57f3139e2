#pragma once
/// Study figures (paper Fig. 7 and 8): grouped bar charts of means with standard-error bars.

#include <string>
#include <vector>

#include "g2p/core/canvas.h"

namespace g2p::eval {

/// One group of bars (e.g. a gesture), one bar per series (e.g. a policy).
struct BarGroup {
  std::string label;
  std::vector<double> mean;  // one per series; NaN draws no bar
  std::vector<double> se;    // standard error per series (error bar +- se); NaN draws none
};

struct BarChartSpec {
  std::string title;
  std::string y_label;
  std::vector<std::string> series;  // legend names
  std::vector<Color> colors;        // one per series (defaults used when empty)
  double y_min = 0.0;
  double y_max = 0.0;  // 0: from the data
  int width = 720, height = 420;
};

/// Draws the chart onto a canvas (for contact sheets) and returns it.
std::unique_ptr<Canvas> DrawBarChart(const BarChartSpec& spec, const std::vector<BarGroup>& groups);
/// Draws and writes a PNG atomically. Throws g2p::Error on size mismatches (naming the group).
void WriteBarChart(const std::string& path, const BarChartSpec& spec,
                   const std::vector<BarGroup>& groups);

/// A family's colour from the policy table (eval/policies.h: MPC grey as in the paper, Gesture2Path
/// blue, expert green, registered policies orange); blue for a name not in the table.
Color PolicyColor(const std::string& policy);

}  // namespace g2p::eval
