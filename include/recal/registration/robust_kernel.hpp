#pragma once
// Robust kernels (M-estimators) for iteratively reweighted least squares: instead of sum r^2 the loop minimises
// sum rho(r), solved as weighted least squares with w(r) = rho'(r) / r recomputed every iteration (Zhang 1997;
// Babin et al. 2019 compare them for ICP). r is the residual size the residual model reports (see
// residual_model.hpp), c > 0 the kernel scale in the same units.
//
// The scale is fixed, or adaptive: c = factor x sigma with sigma = 1.4826 x median(|r|) over the current pairs
// (the median absolute deviation of zero-mean residuals, a consistent estimate of their standard deviation).
//
// Kernels are stateless and thread-safe.

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace recal {

class RobustKernel {
 public:
  virtual ~RobustKernel() = default;
  virtual std::string name() const = 0;
  /// The loss rho(r; c).
  virtual double rho(double r, double c) const = 0;
  /// The IRLS weight w(r; c) = rho'(r) / r, in [0, 1].
  virtual double weight(double r, double c) const = 0;
  /// w for a batch: w[i] = weight(r[i], c).
  virtual void weights(const double* r, std::size_t n, double c, double* w) const = 0;
};

/// Implements the batch call once for every kernel; defined (and instantiated) next to the kernels' weight(), where
/// the compiler can inline it into the loop.
template <class Kernel>
class BatchedKernel : public RobustKernel {
 public:
  void weights(const double* r, std::size_t n, double c, double* w) const final;
};

/// Huber: rho = r^2 / 2 for |r| <= c, c |r| - c^2 / 2 beyond; w = 1 for |r| <= c, c / |r| beyond.
/// Convex: keeps the least-squares basin, limits the pull of far pairs.
class HuberKernel final : public BatchedKernel<HuberKernel> {
 public:
  std::string name() const override { return "huber"; }
  double rho(double r, double c) const override;
  double weight(double r, double c) const override;
};

/// Cauchy (Lorentzian): rho = c^2 / 2 log(1 + (r / c)^2); w = 1 / (1 + (r / c)^2).
class CauchyKernel final : public BatchedKernel<CauchyKernel> {
 public:
  std::string name() const override { return "cauchy"; }
  double rho(double r, double c) const override;
  double weight(double r, double c) const override;
};

/// Tukey biweight: rho = c^2 / 6 (1 - (1 - (r / c)^2)^3) for |r| <= c, c^2 / 6 beyond;
/// w = (1 - (r / c)^2)^2 for |r| <= c, 0 beyond. Redescending: pairs beyond c have no influence at all.
class TukeyKernel final : public BatchedKernel<TukeyKernel> {
 public:
  std::string name() const override { return "tukey"; }
  double rho(double r, double c) const override;
  double weight(double r, double c) const override;
};

/// Geman-McClure: rho = (r^2 / 2) / (1 + (r / c)^2); w = 1 / (1 + (r / c)^2)^2. Redescending, smooth.
class GemanMcClureKernel final : public BatchedKernel<GemanMcClureKernel> {
 public:
  std::string name() const override { return "geman_mcclure"; }
  double rho(double r, double c) const override;
  double weight(double r, double c) const override;
};

/// How the loop chooses the kernel scale c each iteration.
struct KernelScale {
  double value = 0.01;     ///< fixed c, in the residual's units ([m] for all but GICP, see residual_model.hpp)
  bool adaptive = false;   ///< c = mad_factor x 1.4826 x median |r| of the current pairs
  double mad_factor = 3.0; ///< adaptive only: how many robust standard deviations a residual may reach
  double min_value = 1e-4; ///< adaptive only: lower bound of c, so exact data does not collapse the scale
};

/// "huber", "cauchy", "tukey", "geman_mcclure" (also "geman-mcclure", "gm"); nullptr for "none" or "".
/// Throws recal::Error (kUsage) for other names.
std::unique_ptr<RobustKernel> make_robust_kernel(const std::string& name);
/// The names make_robust_kernel takes, "none" first (a CLI's choices; the aliases left out).
const std::vector<std::string>& robust_kernel_names();

}  // namespace recal
