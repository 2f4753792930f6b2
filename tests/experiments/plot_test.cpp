#include "recal/lab/plot.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <opencv2/imgcodecs.hpp>

#include "recal/core/error.hpp"
#include "support/test_data.hpp"

namespace recal::plot {
namespace {

// Pixels whose colour is exactly `c` (the centre of an anti-aliased 2 px line or a filled marker is).
int count_colour(const cv::Mat& img, const Color& c) {
  int n = 0;
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      if (p[0] == c.b && p[1] == c.g && p[2] == c.r) ++n;
    }
  }
  return n;
}

Series line(const std::string& label, double slope, double offset) {
  Series s;
  s.label = label;
  for (int i = 0; i <= 40; ++i) {
    s.x.push_back(0.1 * i);
    s.y.push_back(offset + slope * 0.1 * i);
  }
  return s;
}

Figure three_series() {
  Figure f;
  f.title = "three lines";
  Panel p;
  p.title = "linear";
  p.x_label = "x [m]";
  p.y_label = "y [m]";
  p.series = {line("a", 1, 0), line("b", -1, 4), line("c", 0.2, 1)};
  f.panels.push_back(p);
  return f;
}

TEST(NiceTicks, StepsOfOneTwoOrFiveCoverTheRange) {
  EXPECT_EQ(nice_ticks(0, 4), (std::vector<double>{0, 1, 2, 3, 4}));
  EXPECT_EQ(nice_ticks(0, 90, 10), (std::vector<double>{0, 10, 20, 30, 40, 50, 60, 70, 80, 90}));
  for (const auto& [lo, hi] : std::vector<std::pair<double, double>>{{-0.013, 0.021}, {3.7, 3.9}, {-250, 1e4}}) {
    const std::vector<double> t = nice_ticks(lo, hi);
    ASSERT_GE(t.size(), 3u) << lo << " " << hi;
    EXPECT_LE(t.front(), lo);
    EXPECT_GE(t.back(), hi);
    const double step = t[1] - t[0];
    const double mantissa = step / std::pow(10.0, std::floor(std::log10(step)));
    EXPECT_TRUE(std::abs(mantissa - 1) < 1e-9 || std::abs(mantissa - 2) < 1e-9 || std::abs(mantissa - 2.5) < 1e-9 ||
                std::abs(mantissa - 5) < 1e-9)
        << "step " << step;
    for (std::size_t i = 1; i < t.size(); ++i) EXPECT_NEAR(t[i] - t[i - 1], step, 1e-9 * step);
  }
  EXPECT_THROW(nice_ticks(0, std::numeric_limits<double>::infinity()), Error);
}

TEST(Plot, EverySeriesIsDrawnInItsOwnColour) {
  const Figure f = three_series();
  const cv::Mat img = render_figure(f);
  EXPECT_EQ(img.cols, f.width_px);
  EXPECT_EQ(img.rows, 44 + f.panel_height_px);
  EXPECT_EQ(img.type(), CV_8UC3);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_GT(count_colour(img, palette_color(i)), 150) << "series " << i;
  // Without the second series its colour is gone (the test can fail).
  Figure two = f;
  two.panels[0].series.erase(two.panels[0].series.begin() + 1);
  two.panels[0].series[1].color = palette_color(2);
  EXPECT_EQ(count_colour(render_figure(two), palette_color(1)), 0);
}

TEST(Plot, ExplicitColoursAndMarkersWin) {
  Figure f = three_series();
  const Color magenta{250, 0, 250};
  f.panels[0].series[0].color = magenta;
  f.panels[0].series[0].marker = Marker::kSquare;
  const cv::Mat img = render_figure(f);
  EXPECT_GT(count_colour(img, magenta), 150);
  EXPECT_EQ(count_colour(img, palette_color(0)), 0);
}

TEST(Plot, StackedLogPanelsWithGapsAndFloors) {
  Figure f;
  f.panel_height_px = 300;
  Panel mse;
  mse.y_scale = Scale::kLog10;
  mse.y_floor = 1e-14;
  Series s = line("with zeros and NaN", 1, 0);
  for (std::size_t i = 0; i < s.y.size(); ++i) s.y[i] = std::pow(10.0, -12 + 0.3 * static_cast<double>(i));
  s.y[3] = 0;                                          // drawn on the floor
  s.y[10] = std::numeric_limits<double>::quiet_NaN();  // a gap
  mse.series.push_back(s);
  Panel no_floor = mse;
  no_floor.y_floor.reset();  // zero and NaN both break the line
  no_floor.reference_lines.push_back({1e-3, "threshold"});
  Panel dashed;
  Series d = line("dashed", 2, 1);
  d.line = LineStyle::kDashed;
  d.marker = Marker::kNone;
  dashed.series.push_back(d);
  f.panels = {mse, no_floor, dashed};
  const cv::Mat img = render_figure(f);
  EXPECT_EQ(img.rows, 3 * 300);
  // Each panel shows the series colour.
  for (int k = 0; k < 3; ++k) {
    const cv::Mat band = img(cv::Rect(0, 300 * k, img.cols, 300)).clone();
    EXPECT_GT(count_colour(band, palette_color(0)), 50) << "panel " << k;
  }
}

TEST(Plot, WritesAReadablePng) {
  testing::TempDir dir;
  const auto file = dir / "plot.png";
  write_figure_png(three_series(), file);
  const std::string bytes = testing::read_file(file);
  ASSERT_GT(bytes.size(), 8u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  const cv::Mat back = cv::imread(file.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(back.empty());
  EXPECT_EQ(back.cols, 1000);
  EXPECT_EQ(back.rows, 44 + 430);
  EXPECT_GT(count_colour(back, palette_color(2)), 150);  // PNG is lossless
  EXPECT_THROW(write_figure_png(three_series(), dir / "missing" / "plot.png"), Error);
}

TEST(Plot, RejectsWhatItCannotDraw) {
  EXPECT_THROW(render_figure(Figure{}), Error);
  Figure f = three_series();
  f.panels[0].series[0].y.pop_back();
  EXPECT_THROW(render_figure(f), Error);
  f = three_series();
  f.panels[0].y_scale = Scale::kLog10;
  f.panels[0].y_min = 0.0;
  EXPECT_THROW(render_figure(f), Error);
  f = three_series();
  f.panels[0].x_min = 2;
  f.panels[0].x_max = 1;
  EXPECT_THROW(render_figure(f), Error);
  f = three_series();
  f.width_px = 100;
  EXPECT_THROW(render_figure(f), Error);
  // An empty panel or one with only non-finite data still draws its axes.
  f = three_series();
  f.panels[0].series.clear();
  EXPECT_NO_THROW(render_figure(f));
  Series nan_only;
  nan_only.x = {1, 2};
  nan_only.y = {std::nan(""), std::nan("")};
  f.panels[0].series.push_back(nan_only);
  EXPECT_NO_THROW(render_figure(f));
}

}  // namespace
}  // namespace recal::plot
