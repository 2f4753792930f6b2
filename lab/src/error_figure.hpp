#pragma once
// The three-panel figure every experiment with a ground truth draws: MSE, translation error and rotation error
// (all log10) against one swept quantity, one series per method.

#include <string>
#include <vector>

#include "recal/lab/methods.hpp"
#include "recal/lab/plot.hpp"

namespace recal::experiments {

struct ErrorFigure {
  plot::Figure figure;  ///< panels: 0 MSE, 1 translation error, 2 rotation error
  /// Adds one method's series to the three panels: x values, MSE [m^2], translation error [m], rotation [deg].
  void add(const std::string& label, const std::vector<double>& x, const std::vector<double>& mse_m2,
           const std::vector<double>& translation_m, const std::vector<double>& rotation_deg,
           plot::LineStyle line = plot::LineStyle::kSolid);
};

/// Titles, labels, log axes, floors for exact results and dashed lines at the correctness thresholds.
ErrorFigure make_error_figure(const std::string& title, const std::string& mse_title, const std::string& x_label,
                              const CorrectnessThresholds& thresholds);

}  // namespace recal::experiments
