#include "error_figure.hpp"

#include "recal/lab/report.hpp"

namespace recal::experiments {

void ErrorFigure::add(const std::string& label, const std::vector<double>& x, const std::vector<double>& mse_m2,
                      const std::vector<double>& translation_m, const std::vector<double>& rotation_deg,
                      plot::LineStyle line) {
  const std::vector<double>* ys[] = {&mse_m2, &translation_m, &rotation_deg};
  for (std::size_t k = 0; k < 3; ++k) {
    plot::Series s;
    s.label = label;
    s.x = x;
    s.y = *ys[k];
    s.line = line;
    figure.panels[k].series.push_back(std::move(s));
  }
}

ErrorFigure make_error_figure(const std::string& title, const std::string& mse_title, const std::string& x_label,
                              const CorrectnessThresholds& thresholds) {
  ErrorFigure f;
  f.figure.title = title;
  f.figure.panel_height_px = 360;
  plot::Panel mse, translation, rotation;
  mse.title = mse_title;
  mse.y_label = "MSE [m^2]";
  translation.title = "True translation error |t - t_true|";
  translation.y_label = "error [m]";
  rotation.title = "True rotation error";
  rotation.y_label = "error [deg]";
  // Exact alignment of float clouds leaves an MSE near 1e-15 m^2 and errors near zero: floors keep them in view.
  mse.y_floor = 1e-14;
  translation.y_floor = 1e-7;
  rotation.y_floor = 1e-5;
  translation.reference_lines.push_back(
      {thresholds.translation_m, "correct below " + fixed_text(thresholds.translation_m * 100, 0) + " cm"});
  rotation.reference_lines.push_back(
      {thresholds.rotation_deg, "correct below " + fixed_text(thresholds.rotation_deg, 0) + " deg"});
  for (plot::Panel* p : {&mse, &translation, &rotation}) {
    p->x_label = x_label;
    p->y_scale = plot::Scale::kLog10;
  }
  f.figure.panels = {mse, translation, rotation};
  return f;
}

}  // namespace recal::experiments
