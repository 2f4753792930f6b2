#pragma once
// Line plots for experiment reports, drawn with OpenCV (anti-aliased lines and Hershey text) and written as PNG.
//
// A Figure is a title over one or more Panels stacked vertically. A Panel has its own axes (linear or log10 y),
// title, axis labels, a legend on its right (as many entries as fit), optional horizontal reference lines and any
// number of Series. Axis ranges not given are taken from the data and widened to "nice" tick values (1, 2, 2.5 or
// 5 x 10^k steps; decades on a log axis). Points that are not finite, or not positive on a log axis, break the line (unless the panel has
// a y_floor, which draws smaller values on the floor instead). Series without an explicit colour or marker take
// the next ones of a fixed palette, so the same series index always gets the same look.
//
// Coordinates are whatever the caller plots (units go in the axis labels). Thread-safety: pure functions of their
// arguments; concurrent calls are safe.

#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace recal::plot {

struct Color {
  std::uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Color& other) const { return r == other.r && g == other.g && b == other.b; }
};

/// The i-th colour of the palette (ten well-separated colours, then repeating).
Color palette_color(std::size_t i);

enum class Marker { kNone, kCircle, kSquare, kTriangle, kDiamond, kCross, kPlus, kTriangleDown };
/// The i-th marker shape (seven shapes, then repeating; never kNone).
Marker palette_marker(std::size_t i);

enum class LineStyle { kSolid, kDashed, kNone };
enum class Scale { kLinear, kLog10 };

struct Series {
  std::string label;      ///< legend text; empty: not listed in the legend
  std::vector<double> x;  ///< same length as y
  std::vector<double> y;
  std::optional<Color> color;    ///< unset: palette_color(series index)
  std::optional<Marker> marker;  ///< unset: palette_marker(series index)
  LineStyle line = LineStyle::kSolid;
  int line_width_px = 2;
  /// Draw a marker on every n-th point only (0: choose so that about 24 markers show).
  int marker_every = 0;
};

/// A horizontal line across the panel, e.g. a success threshold.
struct ReferenceLine {
  double y = 0;
  std::string label;  ///< written at the right end, above the line
  Color color{110, 110, 110};
};

struct Panel {
  std::string title;
  std::string x_label;
  std::string y_label;
  Scale y_scale = Scale::kLinear;
  std::optional<double> x_min, x_max, y_min, y_max;  ///< unset: from the data
  /// Log axes: values below this (zero included) are drawn at it instead of being left out.
  std::optional<double> y_floor;
  std::vector<Series> series;
  std::vector<ReferenceLine> reference_lines;
};

struct Figure {
  std::string title;
  std::vector<Panel> panels;  ///< stacked top to bottom
  int width_px = 1000;
  int panel_height_px = 430;
};

/// Tick values covering [lo, hi] with about `target_count` ticks at a step of 1, 2, 2.5 or 5 x 10^k; lo and hi are
/// widened to the nearest ticks outside them. Throws recal::Error (kUsage) unless lo and hi are finite.
std::vector<double> nice_ticks(double lo, double hi, int target_count = 6);

/// Draws the figure (BGR, 8 bits per channel). Throws recal::Error (kUsage) for an empty figure, a series whose x
/// and y differ in length, a log panel with a non-positive explicit range or floor, or sizes too small to draw in.
cv::Mat render_figure(const Figure& figure);

/// render_figure + PNG file. Throws recal::Error (kRuntime) when the file cannot be written.
void write_figure_png(const Figure& figure, const std::filesystem::path& file);

}  // namespace recal::plot
