#include "recal/lab/plot.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "recal/core/error.hpp"
#include "recal/io/image_io.hpp"

namespace recal::plot {
namespace {

// Colours chosen to stay apart for colour-blind readers and in greyscale print (the Tableau 10 hues, re-ordered so
// that the first five differ most).
constexpr std::array<Color, 10> kPalette = {{{31, 119, 180},
                                             {214, 39, 40},
                                             {44, 160, 44},
                                             {255, 127, 14},
                                             {148, 103, 189},
                                             {140, 86, 75},
                                             {227, 119, 194},
                                             {23, 190, 207},
                                             {127, 127, 127},
                                             {188, 189, 34}}};
constexpr std::array<Marker, 7> kMarkers = {Marker::kCircle,  Marker::kSquare, Marker::kTriangle,    Marker::kDiamond,
                                            Marker::kCross,   Marker::kPlus,   Marker::kTriangleDown};

const Color kBackground{255, 255, 255};
const Color kText{40, 40, 40};
const Color kFrame{70, 70, 70};
const Color kGrid{228, 228, 228};
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTickFontScale = 0.48;
constexpr double kLabelFontScale = 0.56;
constexpr double kPanelTitleScale = 0.62;
constexpr double kFigureTitleScale = 0.78;
// Sub-pixel precision of line end points (cv::line's `shift`): coordinates are multiplied by 2^4.
constexpr int kShift = 4;
constexpr double kShiftScale = 16.0;

cv::Scalar bgr(const Color& c) { return cv::Scalar(c.b, c.g, c.r); }

enum class HAlign { kLeft, kCentre, kRight };
enum class VAlign { kTop, kMiddle, kBaseline };

cv::Size text_size(const std::string& text, double scale, int thickness = 1) {
  int baseline = 0;
  return cv::getTextSize(text, kFont, scale, thickness, &baseline);
}

// Draws `text` with its anchor at `at`; returns its width.
int draw_text(cv::Mat& img, const std::string& text, cv::Point at, double scale, const Color& color, HAlign h,
              VAlign v, int thickness = 1) {
  const cv::Size size = text_size(text, scale, thickness);
  int x = at.x, y = at.y;
  if (h == HAlign::kCentre) x -= size.width / 2;
  if (h == HAlign::kRight) x -= size.width;
  if (v == VAlign::kTop) y += size.height;
  if (v == VAlign::kMiddle) y += size.height / 2;
  cv::putText(img, text, {x, y}, kFont, scale, bgr(color), thickness, cv::LINE_AA);
  return size.width;
}

// "10" with a raised, smaller exponent, right-aligned at `at` (vertically centred on it).
void draw_power_of_ten(cv::Mat& img, int exponent, cv::Point at, const Color& color) {
  const std::string base = "10", power = std::to_string(exponent);
  const double power_scale = kTickFontScale * 0.75;
  const cv::Size base_size = text_size(base, kTickFontScale), power_size = text_size(power, power_scale);
  const int left = at.x - base_size.width - power_size.width - 1;
  const int baseline = at.y + base_size.height / 2;
  cv::putText(img, base, {left, baseline}, kFont, kTickFontScale, bgr(color), 1, cv::LINE_AA);
  cv::putText(img, power, {left + base_size.width + 1, baseline - base_size.height / 2 - 1}, kFont, power_scale,
              bgr(color), 1, cv::LINE_AA);
}

// Text turned 90 degrees counter-clockwise, centred vertically on `centre_y`, its left edge at `left`.
void draw_vertical_text(cv::Mat& img, const std::string& text, int left, int centre_y, double scale,
                        const Color& color) {
  if (text.empty()) return;
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, kFont, scale, 1, &baseline);
  cv::Mat strip(size.height + baseline + 4, size.width + 4, CV_8UC3, bgr(kBackground));
  cv::putText(strip, text, {2, size.height + 2}, kFont, scale, bgr(color), 1, cv::LINE_AA);
  cv::Mat turned;
  cv::rotate(strip, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
  cv::Rect where(left, centre_y - turned.rows / 2, turned.cols, turned.rows);
  where &= cv::Rect(0, 0, img.cols, img.rows);
  if (where.area() == 0) return;
  turned(cv::Rect(0, 0, where.width, where.height)).copyTo(img(where));
}

// Fewest decimals that print every tick exactly (up to 1e-9 of the step).
int tick_decimals(const std::vector<double>& ticks, double step) {
  for (int d = 0; d <= 8; ++d) {
    const double scale = std::pow(10.0, d);
    bool exact = true;
    for (double v : ticks) exact = exact && std::abs(std::round(v * scale) / scale - v) <= 1e-9 * step;
    if (exact) return d;
  }
  return 8;
}

std::string tick_label(double v, int decimals) {
  char buffer[64];
  if (std::abs(v) >= 1e6) {
    std::snprintf(buffer, sizeof buffer, "%.3g", v);
  } else {
    std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  }
  std::string s = buffer;
  if (s.find_first_not_of("-0.") == std::string::npos && s[0] == '-') s.erase(0, 1);  // "-0" -> "0"
  return s;
}

// The 1 / 2 / 2.5 / 5 x 10^k step for [lo, hi] that gives about `target` ticks without widening the range much:
// each widened unit of range costs as much as four ticks away from the target.
double nice_step(double lo, double hi, int target) {
  const double range = hi - lo;
  const double raw = range / std::max(1, target - 1);
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  double best_step = decade, best_score = std::numeric_limits<double>::infinity();
  for (double d : {decade / 10, decade, decade * 10}) {
    for (double m : {1.0, 2.0, 2.5, 5.0}) {
      const double step = d * m;
      const double a = std::floor(lo / step + 1e-9) * step, b = std::ceil(hi / step - 1e-9) * step;
      const double n = std::round((b - a) / step) + 1;
      if (n < 3 || n > 13) continue;
      const double score = std::abs(n - target) + 40 * ((b - a) - range) / range;
      if (score < best_score) {
        best_score = score;
        best_step = step;
      }
    }
  }
  return best_step;
}

std::vector<double> ticks_within(double lo, double hi, double step) {
  std::vector<double> ticks;
  const double first = std::ceil(lo / step - 1e-9);
  for (double k = first;; k += 1) {
    const double v = k * step;
    if (v > hi + 1e-9 * step) break;
    ticks.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
    if (ticks.size() > 1000) break;
  }
  return ticks;
}

// One axis after layout: the range in axis units (log10 of the value on a log axis), major ticks and labels.
struct AxisLayout {
  double lo = 0, hi = 1;          // axis units
  std::vector<double> major;      // axis units
  std::vector<double> minor;      // axis units (log axes only)
  std::vector<std::string> labels;
  std::vector<int> powers;        // log axes: the exponent of each major tick
  bool log = false;
};

struct DataRange {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return !(lo <= hi); }
};

AxisLayout linear_axis(DataRange data, std::optional<double> fixed_lo, std::optional<double> fixed_hi, int target) {
  if (fixed_lo) data.lo = *fixed_lo;
  if (fixed_hi) data.hi = *fixed_hi;
  if (data.empty()) data = DataRange{0, 1};
  if (data.hi - data.lo <= 1e-12 * std::max(1.0, std::abs(data.hi))) {
    const double pad = std::max(0.5, std::abs(data.hi) * 0.1);
    if (!fixed_lo) data.lo -= pad;
    if (!fixed_hi) data.hi += pad;
    if (data.hi <= data.lo) data.hi = data.lo + 1;
  }
  const double step = nice_step(data.lo, data.hi, target);
  AxisLayout axis;
  axis.lo = fixed_lo ? *fixed_lo : std::floor(data.lo / step + 1e-9) * step;
  axis.hi = fixed_hi ? *fixed_hi : std::ceil(data.hi / step - 1e-9) * step;
  axis.major = ticks_within(axis.lo, axis.hi, step);
  const int decimals = tick_decimals(axis.major, step);
  for (double v : axis.major) axis.labels.push_back(tick_label(v, decimals));
  return axis;
}

AxisLayout log_axis(DataRange data_log10, std::optional<double> fixed_lo, std::optional<double> fixed_hi,
                    std::optional<double> floor_log10) {
  AxisLayout axis;
  axis.log = true;
  if (data_log10.empty()) data_log10 = DataRange{0, 1};
  axis.lo = fixed_lo ? std::log10(*fixed_lo) : std::floor(data_log10.lo + 1e-9);
  // Values drawn on the floor: the axis reaches half a decade below it, so that they stay off the frame.
  if (!fixed_lo && floor_log10 && data_log10.lo <= *floor_log10 + 1e-9) axis.lo = *floor_log10 - 0.5;
  axis.hi = fixed_hi ? std::log10(*fixed_hi) : std::ceil(data_log10.hi - 1e-9);
  if (axis.hi - axis.lo < 1e-9) axis.hi = axis.lo + 1;
  const int first = static_cast<int>(std::ceil(axis.lo - 1e-9)), last = static_cast<int>(std::floor(axis.hi + 1e-9));
  const int decades = std::max(1, last - first);
  const int every = std::max(1, (decades + 7) / 8);
  for (int k = first; k <= last; ++k) {
    if ((k - first) % every != 0) continue;
    axis.major.push_back(k);
    axis.powers.push_back(k);
  }
  if (decades <= 6) {
    for (int k = first - 1; k <= last; ++k) {
      for (int m = 2; m <= 9; ++m) {
        const double v = k + std::log10(static_cast<double>(m));
        if (v > axis.lo && v < axis.hi) axis.minor.push_back(v);
      }
    }
  }
  return axis;
}

// Maps data to pixels inside the plot rectangle (coordinates relative to that rectangle).
struct Mapping {
  AxisLayout x, y;
  double width = 1, height = 1;
  std::optional<double> y_floor_log10;

  double px(double vx) const { return (vx - x.lo) / (x.hi - x.lo) * width; }
  double py_axis(double v_axis) const { return height - (v_axis - y.lo) / (y.hi - y.lo) * height; }
  // The axis value of a data y, or NaN when it cannot be drawn.
  double y_axis_value(double vy) const {
    if (!std::isfinite(vy)) return std::numeric_limits<double>::quiet_NaN();
    if (!y.log) return vy;
    if (y_floor_log10) return vy > 0 ? std::max(std::log10(vy), *y_floor_log10) : *y_floor_log10;
    return vy > 0 ? std::log10(vy) : std::numeric_limits<double>::quiet_NaN();
  }
};

cv::Point fixed_point(const cv::Point2d& p) {
  return {static_cast<int>(std::lround(p.x * kShiftScale)), static_cast<int>(std::lround(p.y * kShiftScale))};
}

void draw_segment(cv::Mat& roi, cv::Point2d a, cv::Point2d b, const Color& color, int width) {
  cv::line(roi, fixed_point(a), fixed_point(b), bgr(color), width, cv::LINE_AA, kShift);
}

// A dashed polyline piece; `phase` [px] carries the dash pattern over from the previous piece.
void draw_dashed(cv::Mat& roi, cv::Point2d a, cv::Point2d b, const Color& color, int width, double& phase) {
  constexpr double kOn = 9, kPeriod = 15;
  const cv::Point2d d = b - a;
  const double length = std::hypot(d.x, d.y);
  double s = 0;
  while (s < length) {
    const double in_period = std::fmod(phase + s, kPeriod);
    const double run = in_period < kOn ? kOn - in_period : kPeriod - in_period;
    const double e = std::min(length, s + run);
    if (in_period < kOn) draw_segment(roi, a + d * (s / length), a + d * (e / length), color, width);
    s = e;
  }
  phase = std::fmod(phase + length, kPeriod);
}

void draw_marker(cv::Mat& img, Marker marker, cv::Point2d c, const Color& color, double r) {
  const cv::Scalar col = bgr(color);
  auto poly = [&](std::initializer_list<cv::Point2d> corners) {
    std::vector<cv::Point> pts;
    for (const cv::Point2d& p : corners) pts.push_back(fixed_point(c + p));
    cv::fillConvexPoly(img, pts, col, cv::LINE_AA, kShift);
  };
  switch (marker) {
    case Marker::kNone: return;
    case Marker::kCircle:
      cv::circle(img, fixed_point(c), static_cast<int>(std::lround(r * kShiftScale)), col, cv::FILLED, cv::LINE_AA,
                 kShift);
      return;
    case Marker::kSquare: poly({{-r, -r}, {r, -r}, {r, r}, {-r, r}}); return;
    case Marker::kTriangle: poly({{0, -1.25 * r}, {1.15 * r, 0.9 * r}, {-1.15 * r, 0.9 * r}}); return;
    case Marker::kTriangleDown: poly({{0, 1.25 * r}, {1.15 * r, -0.9 * r}, {-1.15 * r, -0.9 * r}}); return;
    case Marker::kDiamond: poly({{0, -1.35 * r}, {1.1 * r, 0}, {0, 1.35 * r}, {-1.1 * r, 0}}); return;
    case Marker::kCross:
      draw_segment(img, c + cv::Point2d(-r, -r), c + cv::Point2d(r, r), color, 2);
      draw_segment(img, c + cv::Point2d(-r, r), c + cv::Point2d(r, -r), color, 2);
      return;
    case Marker::kPlus:
      draw_segment(img, c + cv::Point2d(-1.2 * r, 0), c + cv::Point2d(1.2 * r, 0), color, 2);
      draw_segment(img, c + cv::Point2d(0, -1.2 * r), c + cv::Point2d(0, 1.2 * r), color, 2);
      return;
  }
}

struct SeriesLook {
  Color color;
  Marker marker;
};

SeriesLook look_of(const Series& s, std::size_t index) {
  return {s.color.value_or(palette_color(index)), s.marker.value_or(palette_marker(index))};
}

constexpr double kMarkerRadius = 4.2;

void draw_series(cv::Mat& roi, const Series& s, std::size_t index, std::size_t count, const Mapping& m) {
  const SeriesLook look = look_of(s, index);
  std::vector<cv::Point2d> pts(s.x.size());
  std::vector<bool> ok(s.x.size());
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    const double ya = m.y_axis_value(s.y[i]);
    ok[i] = std::isfinite(s.x[i]) && std::isfinite(ya);
    if (ok[i]) pts[i] = {m.px(s.x[i]), m.py_axis(ya)};
  }
  if (s.line != LineStyle::kNone) {
    double phase = 0;
    for (std::size_t i = 1; i < pts.size(); ++i) {
      if (!ok[i - 1] || !ok[i]) {
        phase = 0;
        continue;
      }
      if (s.line == LineStyle::kSolid) {
        draw_segment(roi, pts[i - 1], pts[i], look.color, s.line_width_px);
      } else {
        draw_dashed(roi, pts[i - 1], pts[i], look.color, s.line_width_px, phase);
      }
    }
  }
  // Markers: a subset, offset per series so that overlapping series still show each one's markers.
  const std::size_t n = pts.size();
  std::size_t every = s.marker_every > 0 ? static_cast<std::size_t>(s.marker_every) : std::max<std::size_t>(1, n / 24);
  const std::size_t offset = every > 1 ? (index * every) / std::max<std::size_t>(count, 1) % every : 0;
  for (std::size_t i = offset; i < n; i += every) {
    if (ok[i]) draw_marker(roi, look.marker, pts[i], look.color, kMarkerRadius);
  }
  // A lone valid point between gaps would be invisible without a marker.
  if (look.marker == Marker::kNone) {
    for (std::size_t i = 0; i < n; ++i) {
      const bool alone = ok[i] && (i == 0 || !ok[i - 1]) && (i + 1 == n || !ok[i + 1]);
      if (alone) draw_marker(roi, Marker::kCircle, pts[i], look.color, 2.5);
    }
  }
}

void check_panel(const Panel& panel) {
  for (const Series& s : panel.series) {
    if (s.x.size() != s.y.size()) {
      throw Error("plot: series '" + s.label + "' has " + std::to_string(s.x.size()) + " x and " +
                      std::to_string(s.y.size()) + " y values",
                  ErrorKind::kUsage);
    }
    if (s.line_width_px < 1 || s.marker_every < 0) {
      throw Error("plot: series '" + s.label + "' needs line_width_px >= 1 and marker_every >= 0", ErrorKind::kUsage);
    }
  }
  if (panel.y_scale == Scale::kLog10) {
    for (const std::optional<double>& v : {panel.y_min, panel.y_max, panel.y_floor}) {
      if (v && !(*v > 0 && std::isfinite(*v))) {
        throw Error("plot: panel '" + panel.title + "' has a log axis with a non-positive bound", ErrorKind::kUsage);
      }
    }
  }
  if (panel.x_min && panel.x_max && !(*panel.x_min < *panel.x_max)) {
    throw Error("plot: panel '" + panel.title + "' needs x_min < x_max", ErrorKind::kUsage);
  }
  if (panel.y_min && panel.y_max && !(*panel.y_min < *panel.y_max)) {
    throw Error("plot: panel '" + panel.title + "' needs y_min < y_max", ErrorKind::kUsage);
  }
}

Mapping layout_axes(const Panel& panel, double width, double height) {
  DataRange xs, ys;
  const bool log = panel.y_scale == Scale::kLog10;
  for (const Series& s : panel.series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      xs.add(s.x[i]);
      if (!log) {
        ys.add(s.y[i]);
      } else if (s.y[i] > 0 || panel.y_floor) {
        ys.add(std::log10(panel.y_floor ? std::max(s.y[i], *panel.y_floor) : s.y[i]));
      }
    }
  }
  for (const ReferenceLine& r : panel.reference_lines) {
    if (!std::isfinite(r.y) || (log && r.y <= 0)) continue;
    ys.add(log ? std::log10(r.y) : r.y);
  }
  Mapping m;
  m.width = width;
  m.height = height;
  const int x_target = std::clamp(static_cast<int>(width / 110), 4, 11);
  const int y_target = std::clamp(static_cast<int>(height / 55), 3, 8);
  m.x = linear_axis(xs, panel.x_min, panel.x_max, x_target);
  if (log && panel.y_floor) m.y_floor_log10 = std::log10(*panel.y_floor);
  m.y = log ? log_axis(ys, panel.y_min, panel.y_max, m.y_floor_log10)
            : linear_axis(ys, panel.y_min, panel.y_max, y_target);
  return m;
}

void render_panel(cv::Mat& img, const Panel& panel, cv::Rect area) {
  // Legend column on the right, as wide as its longest label.
  int legend_text = 0;
  for (const Series& s : panel.series) {
    if (!s.label.empty()) legend_text = std::max(legend_text, text_size(s.label, kTickFontScale).width);
  }
  const int legend_width = legend_text > 0 ? std::min(legend_text + 54, area.width / 3) : 0;
  const int left = area.x + 84, right = area.x + area.width - legend_width - 22;
  const int top = area.y + 34, bottom = area.y + area.height - 56;
  if (right - left < 80 || bottom - top < 60) {
    throw Error("plot: panel '" + panel.title + "' is too small to draw", ErrorKind::kUsage);
  }
  const cv::Rect plot_rect(left, top, right - left, bottom - top);
  const Mapping m = layout_axes(panel, plot_rect.width, plot_rect.height);

  // Grid and ticks.
  auto x_pixel = [&](double v) { return left + static_cast<int>(std::lround(m.px(v))); };
  auto y_pixel = [&](double v) { return top + static_cast<int>(std::lround(m.py_axis(v))); };
  for (double v : m.y.minor) {
    const int y = y_pixel(v);
    cv::line(img, {left, y}, {right, y}, bgr(Color{243, 243, 243}), 1, cv::LINE_8);
    cv::line(img, {left, y}, {left + 4, y}, bgr(kFrame), 1, cv::LINE_8);
  }
  for (std::size_t i = 0; i < m.y.major.size(); ++i) {
    const int y = y_pixel(m.y.major[i]);
    cv::line(img, {left, y}, {right, y}, bgr(kGrid), 1, cv::LINE_8);
    cv::line(img, {left - 5, y}, {left, y}, bgr(kFrame), 1, cv::LINE_8);
    if (m.y.log) {
      draw_power_of_ten(img, m.y.powers[i], {left - 8, y}, kText);
    } else {
      draw_text(img, m.y.labels[i], {left - 8, y}, kTickFontScale, kText, HAlign::kRight, VAlign::kMiddle);
    }
  }
  for (std::size_t i = 0; i < m.x.major.size(); ++i) {
    const int x = x_pixel(m.x.major[i]);
    cv::line(img, {x, top}, {x, bottom}, bgr(kGrid), 1, cv::LINE_8);
    cv::line(img, {x, bottom}, {x, bottom + 5}, bgr(kFrame), 1, cv::LINE_8);
    draw_text(img, m.x.labels[i], {x, bottom + 9}, kTickFontScale, kText, HAlign::kCentre, VAlign::kTop);
  }

  // Reference lines, then the data, both clipped to the plot rectangle by drawing into its view.
  cv::Mat roi = img(plot_rect);
  for (const ReferenceLine& r : panel.reference_lines) {
    const double ya = m.y_axis_value(r.y);
    if (!std::isfinite(ya)) continue;
    const double y = m.py_axis(ya);
    double phase = 0;
    draw_dashed(roi, {0, y}, {static_cast<double>(plot_rect.width), y}, r.color, 1, phase);
    if (!r.label.empty()) {
      draw_text(roi, r.label, {plot_rect.width - 6, static_cast<int>(y) - 5}, kTickFontScale * 0.9, r.color,
                HAlign::kRight, VAlign::kBaseline);
    }
  }
  for (std::size_t i = 0; i < panel.series.size(); ++i) draw_series(roi, panel.series[i], i, panel.series.size(), m);
  cv::rectangle(img, plot_rect, bgr(kFrame), 1, cv::LINE_8);

  // Titles and labels.
  draw_text(img, panel.title, {(left + right) / 2, area.y + 10}, kPanelTitleScale, kText, HAlign::kCentre,
            VAlign::kTop);
  draw_text(img, panel.x_label, {(left + right) / 2, bottom + 32}, kLabelFontScale, kText, HAlign::kCentre,
            VAlign::kTop);
  draw_vertical_text(img, panel.y_label, area.x + 6, (top + bottom) / 2, kLabelFontScale, kText);

  // Legend: a short line with the marker, then the label.
  int y = top + 10;
  const int x0 = right + 16;
  for (std::size_t i = 0; i < panel.series.size(); ++i) {
    const Series& s = panel.series[i];
    if (s.label.empty()) continue;
    if (y > bottom) break;  // more entries than the panel is tall: the rest stay unlisted
    const SeriesLook look = look_of(s, i);
    if (s.line == LineStyle::kSolid) {
      draw_segment(img, {static_cast<double>(x0), static_cast<double>(y)}, {x0 + 28.0, static_cast<double>(y)},
                   look.color, s.line_width_px);
    } else if (s.line == LineStyle::kDashed) {
      double phase = 0;
      draw_dashed(img, {static_cast<double>(x0), static_cast<double>(y)}, {x0 + 28.0, static_cast<double>(y)},
                  look.color, s.line_width_px, phase);
    }
    draw_marker(img, look.marker, {x0 + 14.0, static_cast<double>(y)}, look.color, kMarkerRadius);
    draw_text(img, s.label, {x0 + 36, y}, kTickFontScale, kText, HAlign::kLeft, VAlign::kMiddle);
    y += 22;
  }
}

}  // namespace

Color palette_color(std::size_t i) { return kPalette[i % kPalette.size()]; }

Marker palette_marker(std::size_t i) { return kMarkers[i % kMarkers.size()]; }

std::vector<double> nice_ticks(double lo, double hi, int target_count) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) throw Error("nice_ticks: bounds must be finite", ErrorKind::kUsage);
  if (hi < lo) std::swap(lo, hi);
  DataRange range;
  range.add(lo);
  range.add(hi);
  return linear_axis(range, std::nullopt, std::nullopt, std::max(2, target_count)).major;
}

cv::Mat render_figure(const Figure& figure) {
  if (figure.panels.empty()) throw Error("plot: a figure needs at least one panel", ErrorKind::kUsage);
  if (figure.width_px < 320 || figure.panel_height_px < 180) {
    throw Error("plot: a figure needs width_px >= 320 and panel_height_px >= 180", ErrorKind::kUsage);
  }
  for (const Panel& panel : figure.panels) check_panel(panel);
  const int title_height = figure.title.empty() ? 0 : 44;
  const int height = title_height + figure.panel_height_px * static_cast<int>(figure.panels.size());
  cv::Mat img(height, figure.width_px, CV_8UC3, bgr(kBackground));
  if (!figure.title.empty()) {
    draw_text(img, figure.title, {figure.width_px / 2, 14}, kFigureTitleScale, kText, HAlign::kCentre, VAlign::kTop,
              2);
  }
  for (std::size_t k = 0; k < figure.panels.size(); ++k) {
    const cv::Rect area(0, title_height + figure.panel_height_px * static_cast<int>(k), figure.width_px,
                        figure.panel_height_px);
    render_panel(img, figure.panels[k], area);
  }
  return img;
}

void write_figure_png(const Figure& figure, const std::filesystem::path& file) {
  const cv::Mat img = render_figure(figure);
  ColorImage rgb(img.cols, img.rows);
  for (int v = 0; v < img.rows; ++v) {
    const cv::Vec3b* row = img.ptr<cv::Vec3b>(v);
    for (int u = 0; u < img.cols; ++u) rgb.at(u, v) = {row[u][2], row[u][1], row[u][0]};  // BGR -> RGB
  }
  write_color_png(file, rgb, false);
}

}  // namespace recal::plot
