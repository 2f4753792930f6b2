#include "recal/registration/robust_kernel.hpp"

#include <cmath>

#include "recal/core/error.hpp"
#include "recal/core/names.hpp"
#include "robust_weights.hpp"

namespace recal {

// Each kernel: rho(r; c), and w(r; c) = rho'(r) / r from robust_weights.hpp (both even in r).

double HuberKernel::rho(double r, double c) const {
  const double a = std::abs(r);
  return a <= c ? 0.5 * r * r : c * a - 0.5 * c * c;
}
double HuberKernel::weight(double r, double c) const { return detail::huber_weight(std::abs(r) / c); }

double CauchyKernel::rho(double r, double c) const {
  const double u = r / c;
  return 0.5 * c * c * std::log1p(u * u);
}
double CauchyKernel::weight(double r, double c) const { return detail::cauchy_weight(std::abs(r) / c); }

double TukeyKernel::rho(double r, double c) const {
  if (std::abs(r) >= c) return c * c / 6.0;
  const double v = 1.0 - (r / c) * (r / c);
  return c * c / 6.0 * (1.0 - v * v * v);
}
double TukeyKernel::weight(double r, double c) const { return detail::tukey_weight(std::abs(r) / c); }

double GemanMcClureKernel::rho(double r, double c) const {
  const double u = r / c;
  return 0.5 * r * r / (1.0 + u * u);
}
double GemanMcClureKernel::weight(double r, double c) const { return detail::geman_mcclure_weight(std::abs(r) / c); }

template <class Kernel>
void BatchedKernel<Kernel>::weights(const double* r, std::size_t n, double c, double* w) const {
  const Kernel& kernel = static_cast<const Kernel&>(*this);
  for (std::size_t i = 0; i < n; ++i) w[i] = kernel.Kernel::weight(r[i], c);
}

template class BatchedKernel<HuberKernel>;
template class BatchedKernel<CauchyKernel>;
template class BatchedKernel<TukeyKernel>;
template class BatchedKernel<GemanMcClureKernel>;

std::unique_ptr<RobustKernel> make_robust_kernel(const std::string& name) {
  if (name.empty() || name == "none") return nullptr;
  if (name == "huber") return std::make_unique<HuberKernel>();
  if (name == "cauchy") return std::make_unique<CauchyKernel>();
  if (name == "tukey") return std::make_unique<TukeyKernel>();
  if (name == "geman_mcclure" || name == "geman-mcclure" || name == "gm") return std::make_unique<GemanMcClureKernel>();
  throw Error("unknown robust kernel '" + name + "' (" + join_names(robust_kernel_names()) + ")", ErrorKind::kUsage);
}

const std::vector<std::string>& robust_kernel_names() {
  static const std::vector<std::string> names = {"none", "huber", "cauchy", "tukey", "geman_mcclure"};
  return names;
}

}  // namespace recal
