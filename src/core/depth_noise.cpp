#include "recal/core/depth_noise.hpp"

#include <cmath>

#include "recal/core/error.hpp"

namespace recal {

void DepthNoiseModel::validate(const std::string& context) const {
  if (!std::isfinite(a_mm) || !std::isfinite(b_mm_per_m) || !std::isfinite(c_mm_per_m2)) {
    throw Error(context, "depth_noise_mm coefficients must be finite");
  }
  for (double z = 0.2; z <= 5.0 + 1e-9; z += 0.1) {
    const double sigma_mm = a_mm + b_mm_per_m * z + c_mm_per_m2 * z * z;
    if (!(sigma_mm > 0) || sigma_mm > 100) {
      throw Error(context, "depth_noise_mm must give a positive sigma below 100 mm for depths 0.2 - 5 m");
    }
  }
}

}  // namespace recal
