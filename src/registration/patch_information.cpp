#include "recal/registration/patch_information.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "recal/core/error.hpp"

namespace recal {

namespace {

// Median of chi-square with one degree of freedom: what r^2 / sigma^2 has half of its mass below.
constexpr double kChiSquare1Median = 0.45493642311957283;

// Per-patch sums over the samples that land on it.
struct PatchSums {
  std::size_t compared = 0, consistent = 0;
  double sum_d = 0, sum_d2 = 0;          // plane distances of the consistent samples [m, m^2]
  Eigen::Vector3d sum_p = Eigen::Vector3d::Zero();
};

// One patch's measurement (see the header).
struct PatchMeasurement {
  std::size_t patch = 0;
  double r = 0;                          // mean plane distance [m]
  double base_variance = 0;              // s^2 / m' [m^2]
  Eigen::Vector3d mean_point = Eigen::Vector3d::Zero();
};

Vector6d scale_vector(double length_scale_m) {
  Vector6d s;
  s << 1.0 / length_scale_m, 1.0 / length_scale_m, 1.0 / length_scale_m, 1, 1, 1;
  return s;
}

// sigma_sys^2 >= 0 such that median(r^2 / (base + sigma_sys^2)) is chi-square(1)'s median; 0 when the patches'
// own noise already explains the spread.
double systematic_variance(const std::vector<PatchMeasurement>& patches) {
  std::vector<double> ratios(patches.size());
  auto median_ratio = [&](double extra) {
    for (std::size_t k = 0; k < patches.size(); ++k) {
      ratios[k] = patches[k].r * patches[k].r / (patches[k].base_variance + extra);
    }
    const auto middle = ratios.begin() + static_cast<std::ptrdiff_t>(ratios.size() / 2);
    std::nth_element(ratios.begin(), middle, ratios.end());
    return *middle;
  };
  if (patches.empty() || median_ratio(0.0) <= kChiSquare1Median) return 0.0;
  double low = 0.0, high = 0.0;
  for (const PatchMeasurement& p : patches) high = std::max(high, p.r * p.r);
  // The ratio falls as extra grows; bisect to 0.1 % of the variance (about 10 steps), far finer than it matters.
  for (int iteration = 0; iteration < 60 && high - low > 1e-3 * high; ++iteration) {
    const double middle = 0.5 * (low + high);
    (median_ratio(middle) > kChiSquare1Median ? low : high) = middle;
  }
  return high;
}

// Joins the agreeing patches into surfaces (union-find over the 8-neighbourhood of the patch grid) and sums each
// surface's information.
void group_into_surfaces(const ReferencePatches& patches,
                         const std::vector<std::pair<std::size_t, Matrix6d>>& contributions, PatchAnalysis& analysis) {
  std::vector<std::size_t> parent(patches.planes.size());
  for (std::size_t k = 0; k < parent.size(); ++k) parent[k] = k;
  auto root = [&](std::size_t k) {
    while (parent[k] != k) k = parent[k] = parent[parent[k]];
    return k;
  };
  const double cos_max_angle = std::cos(M_PI / 4);
  auto same_surface = [&](std::size_t a, std::size_t b) {
    const PatchPlane& p = patches.planes[a];
    const PatchPlane& q = patches.planes[b];
    return (p.centroid - q.centroid).norm() <= 0.05 * std::min(p.centroid.norm(), q.centroid.norm()) &&
           p.normal.dot(q.normal) >= cos_max_angle;
  };
  const int nx = patches.patches_x, ny = patches.patches_y;
  for (int y = 0; y < ny; ++y) {
    for (int x = 0; x < nx; ++x) {
      const std::size_t a = static_cast<std::size_t>(y * nx + x);
      if (!analysis.agreeing[a]) continue;
      // Each pair once: the neighbours after this patch in scan order.
      for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{-1, 1}, std::pair{0, 1}, std::pair{1, 1}}) {
        const int u = x + dx, v = y + dy;
        if (u < 0 || u >= nx || v >= ny) continue;
        const std::size_t b = static_cast<std::size_t>(v * nx + u);
        if (analysis.agreeing[b] && same_surface(a, b)) parent[root(a)] = root(b);
      }
    }
  }
  std::vector<long> surface_of(parent.size(), -1);
  std::vector<std::size_t> members;
  for (const auto& [patch, contribution] : contributions) {
    long& surface = surface_of[root(patch)];
    if (surface < 0) {
      surface = static_cast<long>(analysis.surface_information.size());
      analysis.surface_information.push_back(Matrix6d::Zero());
      analysis.surface_centroid.push_back(Eigen::Vector3d::Zero());
      members.push_back(0);
    }
    const std::size_t s = static_cast<std::size_t>(surface);
    analysis.surface_information[s] += contribution;
    analysis.surface_centroid[s] += patches.planes[patch].centroid;
    ++members[s];
  }
  for (std::size_t s = 0; s < members.size(); ++s) analysis.surface_centroid[s] /= static_cast<double>(members[s]);
}

// The fit's Cov(n) assumes independent noise; a real sensor's (and the simulator's) is not quite, and the normals
// scatter more than it says (2x in variance on a bare simulated table). Neighbouring patches on one smooth surface
// measure the true scatter: |n_a - n_b|^2 has expectation tr Cov(n_a) + tr Cov(n_b) plus the surface's curvature,
// so the median of their ratio, at least 1, scales every patch's Cov(n) (curved surfaces only make it larger, and
// so the correction more cautious).
void scale_normal_noise_to_neighbours(ReferencePatches& patches) {
  std::vector<double> ratios;
  const int nx = patches.patches_x, ny = patches.patches_y;
  const double cos_same_surface = std::cos(M_PI / 9);  // 20 deg
  for (int y = 0; y < ny; ++y) {
    for (int x = 0; x < nx; ++x) {
      const PatchPlane& a = patches.planes[static_cast<std::size_t>(y * nx + x)];
      if (!a.planar) continue;
      for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{0, 1}}) {
        if (x + dx >= nx || y + dy >= ny) continue;
        const PatchPlane& b = patches.planes[static_cast<std::size_t>((y + dy) * nx + x + dx)];
        if (!b.planar || a.normal.dot(b.normal) < cos_same_surface ||
            (a.centroid - b.centroid).norm() > 0.05 * a.centroid.norm()) {
          continue;
        }
        const double expected = a.normal_covariance.trace() + b.normal_covariance.trace();
        if (expected > 0) ratios.push_back((a.normal - b.normal).squaredNorm() / expected);
      }
    }
  }
  if (ratios.empty()) return;
  const auto middle = ratios.begin() + static_cast<std::ptrdiff_t>(ratios.size() / 2);
  std::nth_element(ratios.begin(), middle, ratios.end());
  // The median of a chi-square with two degrees of freedom (the two in-plane components) over its mean: ln 2.
  patches.normal_noise_scale = std::max(1.0, *middle / std::log(2.0));
  for (PatchPlane& p : patches.planes) p.normal_covariance *= patches.normal_noise_scale;
}

}  // namespace

namespace {

// A plane through the points at `pixels` (PCA), when they are enough and flat enough; unset otherwise.
std::optional<PatchPlane> fit_plane(const PointCloud& organized, const std::vector<std::size_t>& pixels,
                                    double min_points, const DepthNoiseModel& noise, const PatchOptions& options) {
  if (pixels.size() < 3 || static_cast<double>(pixels.size()) < min_points) return std::nullopt;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sum_outer = Eigen::Matrix3d::Zero();
  for (const std::size_t i : pixels) {
    const Eigen::Vector3d p = organized.points[i].cast<double>();
    sum += p;
    sum_outer += p * p.transpose();
  }
  const double count = static_cast<double>(pixels.size());
  const Eigen::Vector3d centroid = sum / count;
  const Eigen::Matrix3d scatter = sum_outer / count - centroid * centroid.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pca(0.5 * (scatter + scatter.transpose()));
  const Eigen::Vector3d lambda = pca.eigenvalues().cwiseMax(0.0);  // ascending
  const double sigma_m = noise.sigma_m(centroid.z());
  const double rms_limit_m = std::max(options.min_plane_rms_floor_m, options.max_plane_rms_sigmas * sigma_m);
  if (!(lambda(1) > 0) || lambda(0) > rms_limit_m * rms_limit_m) return std::nullopt;
  PatchPlane plane;
  plane.planar = true;
  plane.centroid = centroid;
  plane.normal = pca.eigenvectors().col(0);
  if (plane.normal.dot(centroid) > 0) plane.normal = -plane.normal;  // towards the camera at the origin
  // Cov(n) of a least-squares plane: lambda_0 / m per unit of in-plane spread along each in-plane axis. The
  // out-of-plane spread is at least the sensor's noise, so a plane fitted to a noise-free render is not taken as
  // exact.
  const double out_of_plane = std::max(lambda(0), sigma_m * sigma_m);
  const Eigen::Vector3d e1 = pca.eigenvectors().col(1), e2 = pca.eigenvectors().col(2);
  plane.normal_covariance = out_of_plane / count * (e1 * e1.transpose() / lambda(1) + e2 * e2.transpose() / lambda(2));
  plane.difference_variance_m2 = 2 * sigma_m * sigma_m;
  return plane;
}

}  // namespace

ReferencePatches fit_reference_patches(const PointCloud& organized, const DepthNoiseModel& noise,
                                       const PatchOptions& options) {
  if (!organized.organized()) throw Error("patch information: the reference cloud must be organized", ErrorKind::kUsage);
  if (options.patch_px < 2) throw Error("patch information: patch_px must be at least 2", ErrorKind::kUsage);
  ReferencePatches patches;
  const int P = options.patch_px;
  const int width = static_cast<int>(organized.width), height = static_cast<int>(organized.height);
  patches.patch_px = P;
  patches.width = width;
  patches.patches_x = (width + P - 1) / P;
  patches.patches_y = (height + P - 1) / P;
  patches.planes.resize(static_cast<std::size_t>(patches.patches_x) * static_cast<std::size_t>(patches.patches_y));
  patches.plane_of_pixel.assign(organized.size(), -1);
  std::vector<std::size_t> valid, front;
  for (int py = 0; py < patches.patches_y; ++py) {
    for (int px = 0; px < patches.patches_x; ++px) {
      const int u0 = px * P, v0 = py * P, u1 = std::min(width, u0 + P), v1 = std::min(height, v0 + P);
      valid.clear();
      float nearest_m = std::numeric_limits<float>::infinity();
      for (int v = v0; v < v1; ++v) {
        for (int u = u0; u < u1; ++u) {
          const std::size_t i = static_cast<std::size_t>(v) * organized.width + static_cast<std::size_t>(u);
          if (!organized.is_valid(i) || !organized.points[i].allFinite()) continue;
          valid.push_back(i);
          nearest_m = std::min(nearest_m, organized.points[i].z());
        }
      }
      const double pixels = static_cast<double>((u1 - u0) * (v1 - v0));
      std::optional<PatchPlane> plane = fit_plane(organized, valid, options.min_valid_fraction * pixels, noise, options);
      const std::vector<std::size_t>* members = &valid;
      if (!plane && !valid.empty()) {
        // A patch across a depth edge (a table leg before the floor, a box's side before the wall): the surface in
        // front, when it fills enough of the patch, is a plane of its own. Its pixels alone count for it.
        const double band_m = std::max(0.02, 5 * noise.sigma_m(nearest_m));
        front.clear();
        for (const std::size_t i : valid) {
          if (organized.points[i].z() <= nearest_m + band_m) front.push_back(i);
        }
        if (front.size() < valid.size()) {
          plane = fit_plane(organized, front, options.min_front_fraction * pixels, noise, options);
          members = &front;
        }
      }
      if (!plane) continue;
      const int index = py * patches.patches_x + px;
      patches.planes[static_cast<std::size_t>(index)] = *plane;
      for (const std::size_t i : *members) patches.plane_of_pixel[i] = index;
    }
  }
  scale_normal_noise_to_neighbours(patches);
  return patches;
}

PatchAnalysis analyse_patches(const ReferencePatches& patches, const std::vector<PosedSample>& samples,
                              const PatchOptions& options) {
  PatchAnalysis analysis;
  analysis.agreeing.assign(patches.planes.size(), 0);
  analysis.residual_m.assign(patches.planes.size(), 0.0f);
  analysis.variance_m2.assign(patches.planes.size(), 0.0f);
  std::vector<PatchSums> sums(patches.planes.size());
  for (const PosedSample& s : samples) {
    if (s.pixel >= patches.plane_of_pixel.size() || patches.plane_of_pixel[s.pixel] < 0) continue;
    const std::size_t k = static_cast<std::size_t>(patches.plane_of_pixel[s.pixel]);
    PatchSums& patch = sums[k];
    ++patch.compared;
    if (!s.consistent) continue;
    const Eigen::Vector3d p = s.point.cast<double>();
    const double d = patches.planes[k].normal.dot(p - s.reference_point.cast<double>());
    ++patch.consistent;
    patch.sum_d += d;
    patch.sum_d2 += d * d;
    patch.sum_p += p;
  }

  std::vector<PatchMeasurement> measured;
  for (std::size_t k = 0; k < sums.size(); ++k) {
    const PatchSums& patch = sums[k];
    if (patch.consistent < std::max<std::size_t>(2, options.min_samples) ||
        static_cast<double>(patch.consistent) < options.min_consistent_fraction * static_cast<double>(patch.compared)) {
      continue;
    }
    const double m = static_cast<double>(patch.consistent);
    PatchMeasurement p;
    p.patch = k;
    p.r = patch.sum_d / m;
    const double scatter =
        std::max(patches.planes[k].difference_variance_m2, (patch.sum_d2 - m * p.r * p.r) / (m - 1.0));
    p.base_variance = scatter / m;
    p.mean_point = patch.sum_p / m;
    measured.push_back(p);
  }
  analysis.planar_patches = measured.size();
  const double systematic = systematic_variance(measured);
  analysis.systematic_sigma_m = std::sqrt(systematic);

  Matrix6d H = Matrix6d::Zero();
  Vector6d g = Vector6d::Zero();
  const double k2 = options.agreement_sigmas * options.agreement_sigmas;
  std::vector<std::pair<std::size_t, Matrix6d>> contributions;  // per agreeing patch
  contributions.reserve(measured.size());
  // The normals' noise adds sum w Cov(J) on average, and scatters about that by about sqrt(2 / patches) of it (a
  // chi-square sum): subtracting three of those scatters more than the average leaves what is left information
  // beyond the noise's reach (a bare plane's free directions clamp to zero instead of keeping a chance remainder).
  const double correction = 1.0 + 3.0 * std::sqrt(2.0 / std::max<double>(1.0, static_cast<double>(measured.size())));
  for (const PatchMeasurement& p : measured) {
    const double variance = p.base_variance + systematic;
    analysis.residual_m[p.patch] = static_cast<float>(p.r);
    analysis.variance_m2[p.patch] = static_cast<float>(variance);
    if (!(variance > 0) || p.r * p.r > k2 * variance) continue;
    const PatchPlane& plane = patches.planes[p.patch];
    const double w = 1.0 / variance;
    Vector6d J;
    J.head<3>() = p.mean_point.cross(plane.normal);
    J.tail<3>() = plane.normal;
    Eigen::Matrix<double, 6, 3> A;
    A.topRows<3>() = skew(p.mean_point);
    A.bottomRows<3>() = Eigen::Matrix3d::Identity();
    const Matrix6d contribution = w * (J * J.transpose() - correction * A * plane.normal_covariance * A.transpose());
    H += contribution;
    g += w * J * p.r;
    contributions.emplace_back(p.patch, contribution);
    analysis.centroid += plane.centroid;
    analysis.agreeing[p.patch] = 1;
    ++analysis.agreeing_patches;
  }
  if (analysis.agreeing_patches == 0) return analysis;
  analysis.centroid /= static_cast<double>(analysis.agreeing_patches);
  group_into_surfaces(patches, contributions, analysis);

  // Onto the positive semidefinite cone in the scale-normalised space (rotation as displacement at the data's
  // distance from the camera), where the eigenvalues of rotation and translation are comparable.
  const double L = std::max(0.1, analysis.centroid.norm());
  const Vector6d s = scale_vector(L);
  const Matrix6d normalised = s.asDiagonal() * H * s.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Matrix6d> solver(0.5 * (normalised + normalised.transpose()));
  const Matrix6d clamped =
      solver.eigenvectors() * solver.eigenvalues().cwiseMax(0.0).asDiagonal() * solver.eigenvectors().transpose();
  const Vector6d inverse_s = s.cwiseInverse();
  analysis.information = inverse_s.asDiagonal() * clamped * inverse_s.asDiagonal();
  analysis.gradient = g;
  return analysis;
}

double chi_square_increase(const PatchAnalysis& a, const PatchAnalysis& b, double agreement_sigmas) {
  const double cap = agreement_sigmas * agreement_sigmas;
  const std::size_t n = std::min(a.agreeing.size(), b.agreeing.size());
  double increase = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (!a.agreeing[k] && !b.agreeing[k]) continue;
    const double variance = std::max(a.variance_m2[k], b.variance_m2[k]);
    const auto term = [&](const PatchAnalysis& x) {
      if (!(x.variance_m2[k] > 0)) return cap;  // not measured at this pose
      const double r = x.residual_m[k];
      return std::min(cap, r * r / variance);
    };
    increase += term(b) - term(a);
  }
  return increase;
}

Vector6d PatchAnalysis::step(double max_sigma_m) const {
  if (agreeing_patches == 0) return Vector6d::Zero();
  const double L = std::max(0.1, centroid.norm());
  const Vector6d s = scale_vector(L);
  const Matrix6d normalised = s.asDiagonal() * information * s.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Matrix6d> solver(0.5 * (normalised + normalised.transpose()));
  const Vector6d lambda = solver.eigenvalues();
  // sigma = 1 / sqrt(lambda) in the normalised space: pinned to max_sigma_m when lambda >= 1 / max_sigma_m^2.
  const double cut = std::max(1e-9 * lambda.maxCoeff(), 1.0 / (max_sigma_m * max_sigma_m));
  const Vector6d rhs = solver.eigenvectors().transpose() * (-(s.asDiagonal() * gradient));
  Vector6d coefficients = Vector6d::Zero();
  for (int i = 0; i < 6; ++i) {
    if (lambda(i) >= cut && lambda(i) > 0) coefficients(i) = rhs(i) / lambda(i);
  }
  return s.asDiagonal() * (solver.eigenvectors() * coefficients);
}

PoseUncertainty pose_uncertainty(const Matrix6d& information, const Eigen::Vector3d& point, double length_scale_m) {
  PoseUncertainty u;
  u.point = point;
  const Vector6d s = scale_vector(std::max(1e-3, length_scale_m));
  const Matrix6d normalised = s.asDiagonal() * information * s.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Matrix6d> solver(0.5 * (normalised + normalised.transpose()));
  const Vector6d lambda = solver.eigenvalues();
  const double largest = lambda.maxCoeff();
  Vector6d variance;
  for (int i = 0; i < 6; ++i) {
    variance(i) = largest > 0 && lambda(i) > 1e-12 * largest ? 1.0 / lambda(i)
                                                             : PoseUncertainty::kUnbounded * PoseUncertainty::kUnbounded;
  }
  const Matrix6d normalised_covariance = solver.eigenvectors() * variance.asDiagonal() * solver.eigenvectors().transpose();
  u.covariance = s.asDiagonal() * normalised_covariance * s.asDiagonal();
  // delta = v + w x point = v - [point]_x w.
  Eigen::Matrix<double, 3, 6> B;
  B.leftCols<3>() = -skew(point);
  B.rightCols<3>() = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d translation = B * u.covariance * B.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> t(0.5 * (translation + translation.transpose()));
  u.translation_sigma_m = std::min(PoseUncertainty::kUnbounded, std::sqrt(std::max(0.0, t.eigenvalues()(2))));
  u.weakest_translation = t.eigenvectors().col(2);
  const Eigen::Matrix3d rotation = u.covariance.topLeftCorner<3, 3>();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> r(0.5 * (rotation + rotation.transpose()));
  u.rotation_sigma_rad = std::min(PoseUncertainty::kUnbounded, std::sqrt(std::max(0.0, r.eigenvalues()(2))));
  u.weakest_rotation_axis = r.eigenvectors().col(2);
  return u;
}

}  // namespace recal
