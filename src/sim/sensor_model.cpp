#include "recal/sim/sensor_model.hpp"

#include <algorithm>
#include <cmath>

#include "recal/core/error.hpp"

namespace recal::sim {

double SensorModel::axial_sigma_m(double z, double theta) {
  // Fankhauser, Bloesch, Rodriguez, Kaestner, Hutter, Siegwart: "Kinect v2 for Mobile Robot Navigation: Evaluation
  // and Modeling", ICAR 2015, axial noise model (z in m, sigma in mm).
  constexpr double kHalfPi = 1.5707963267948966;
  const double th = std::clamp(std::abs(theta), 0.0, kHalfPi - 0.01);
  const double grazing = th * th / ((kHalfPi - th) * (kHalfPi - th));
  const double sigma_mm = 1.5 - 0.5 * z + 0.3 * z * z + 0.1 * z * std::sqrt(z) * grazing;
  return std::max(sigma_mm, 0.0) * 1e-3;
}

SensorModel SensorModel::ideal() {
  SensorModel m;
  m.axial_noise = false;
  m.lateral_noise_px = 0.0;
  m.ir_noise = false;
  m.flying_pixels = false;
  m.multipath = false;
  return m;
}

void SensorModel::validate(const std::string& context) const {
  auto need = [&](bool ok, const std::string& what) {
    if (!ok) throw Error(context, what);
  };
  auto finite_nonnegative = [](double x) { return std::isfinite(x) && x >= 0; };
  need(finite_nonnegative(min_depth_m) && std::isfinite(max_depth_m) && min_depth_m < max_depth_m,
       "sensor.min_depth_m must be >= 0 and below sensor.max_depth_m");
  need(finite_nonnegative(noise_scale), "sensor.noise_scale must be >= 0");
  need(finite_nonnegative(lateral_noise_px) && lateral_noise_px <= 5, "sensor.lateral_noise_px must be in [0, 5]");
  need(finite_nonnegative(noise_reference_amplitude), "sensor.noise_reference_amplitude must be >= 0");
  need(std::isfinite(depth_step_m) && depth_step_m > 0, "sensor.depth_step_m must be positive");
  need(max_depth_m / depth_step_m < 65535.0, "sensor.max_depth_m / sensor.depth_step_m must fit in 16 bits");
  need(std::isfinite(ir_gain) && ir_gain > 0, "sensor.ir_gain must be positive");
  need(finite_nonnegative(ir_falloff_exponent), "sensor.ir_falloff_exponent must be >= 0");
  need(finite_nonnegative(ir_shot_noise_gain), "sensor.ir_shot_noise_gain must be >= 0");
  need(finite_nonnegative(ir_read_noise), "sensor.ir_read_noise must be >= 0");
  need(std::isfinite(ir_saturation) && ir_saturation > 0 && ir_saturation <= 65535,
       "sensor.ir_saturation must be in (0, 65535]");
  need(finite_nonnegative(min_amplitude), "sensor.min_amplitude must be >= 0");
  need(std::isfinite(edge_depth_jump_m) && edge_depth_jump_m > 0, "sensor.edge_depth_jump_m must be positive");
  need(std::isfinite(edge_filter_removal) && edge_filter_removal >= 0 && edge_filter_removal <= 1,
       "sensor.edge_filter_removal must be in [0, 1]");
  need(finite_nonnegative(multipath_strength), "sensor.multipath_strength must be >= 0");
  need(std::isfinite(multipath_length_m) && multipath_length_m > 0, "sensor.multipath_length_m must be positive");
}

}  // namespace recal::sim
