#pragma once
// Internal: SVG line charts with round-number axes (ticks at 1, 2, 5 × 10^k, decades on log
// axes), shared by the run plots and the benchmark report; and the XML text escape.
#include <string>
#include <vector>

#include "armplan/config.hpp"

namespace armplan::detail {

/// One line of a chart.
struct ChartSeries {
  std::string name;    ///< legend text (plain text; escaped when written)
  std::string colour;  ///< SVG colour
  std::vector<double> x, y;
  bool dashed = false;
  bool markers = false;  ///< a dot at every point
};

/// Axes and size of a chart.
struct ChartOptions {
  std::string title, x_label, y_label;  ///< plain text
  bool log_x = false, log_y = false;    ///< non-positive values are left out on log axes
  bool y_from_zero = false;             ///< the y axis includes 0 (linear axes)
  bool x_tight = false;  ///< the x axis spans the data exactly (ticks inside), not whole steps
  int width = 640, height = 360;  ///< plot area [px]
  int max_points = 800;           ///< a series with more points is thinned to about this
};

/// Axis ticks: at least 2 values k·s in [lo, hi] widened to whole steps, with s = 1, 2 or 5 ×
/// 10^k chosen so there are about `target` intervals. lo < hi, both finite.
[[nodiscard]] ARMPLAN_API std::vector<double> roundTicks(double lo, double hi, int target = 5);

/// Tick values of a log axis over [lo, hi] (> 0): the decades, and 2 and 5 times them when the
/// range spans fewer than three decades.
[[nodiscard]] ARMPLAN_API std::vector<double> logTicks(double lo, double hi);

/// A tick value as short text: no more digits than the step between ticks needs.
[[nodiscard]] ARMPLAN_API std::string tickLabel(double value, double step);

/// `s` with &, <, >, " and ' escaped for XML text and attributes.
[[nodiscard]] ARMPLAN_API std::string xmlEscape(const std::string& s);

/// The whole chart as an SVG document.
[[nodiscard]] ARMPLAN_API std::string lineChartSvg(const ChartOptions& options,
                                                   const std::vector<ChartSeries>& series);

}  // namespace armplan::detail
