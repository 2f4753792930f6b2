#pragma once
// The sums every least-squares residual model accumulates (internal to the registration area), as a flat array of
// doubles so that block sums can be stored and added in a fixed order (block_reduction.hpp):
//   [0, 21)  upper triangle of H = sum w J^T J, row by row
//   [21, 27) b = sum w J^T r
//   27       cost = 1/2 sum w |r|^2
//   28       number of scalar residuals
//   29       number of pairs

#include <Eigen/Core>

#include "recal/registration/engine/residual_model.hpp"

namespace recal::detail {

inline constexpr std::size_t kSystemWidth = 30;

/// A scalar residual r with Jacobian J (1x6) and weight w.
inline void add_scalar_residual(double* sums, const double* J, double r, double w) {
  int k = 0;
  for (int a = 0; a < 6; ++a) {
    const double wa = w * J[a];
    for (int c = a; c < 6; ++c) sums[k++] += wa * J[c];
    sums[21 + a] += wa * r;
  }
  sums[27] += 0.5 * w * r * r;
  sums[28] += 1;
  sums[29] += 1;
}

/// The rotation rows of H: H_ww += rotation (upper triangle read), H_wv += mixed.
inline void add_rotation_rows(double* sums, const Eigen::Matrix3d& rotation, const Eigen::Matrix3d& mixed) {
  int k = 0;
  for (int a = 0; a < 3; ++a) {
    for (int c = a; c < 3; ++c) sums[k++] += rotation(a, c);
    for (int c = 0; c < 3; ++c) sums[k++] += mixed(a, c);
  }
}

/// H += J_d^T W J_d for a point p = T s with Jacobian J_d = [-[p]x, I] of p(exp(xi) T) and a symmetric W.
inline void add_point_information(double* sums, const Eigen::Vector3d& p, const Eigen::Matrix3d& W) {
  // With P = [p]x and J_d = [-P, I]: J_d^T W J_d = [[-P W P, P W], [-W P, W]] (P^T = -P). P W is three cross
  // products, and so is -P W P: a row x of P W times -P is (p x x^T)^T.
  Eigen::Matrix3d PW, PWP;
  for (int c = 0; c < 3; ++c) PW.col(c) = p.cross(W.col(c));
  for (int r = 0; r < 3; ++r) PWP.row(r) = p.cross(PW.row(r).transpose()).transpose();
  add_rotation_rows(sums, PWP, PW);
  int k = 15;  // the translation rows start after the rotation rows' 6 + 5 + 4 entries
  for (int a = 0; a < 3; ++a) {
    for (int c = a; c < 3; ++c) sums[k++] += W(a, c);  // translation x translation
  }
}

/// b += J_d^T v = [p x v; v] for the same point.
inline void add_point_gradient(double* sums, const Eigen::Vector3d& p, const Eigen::Vector3d& v) {
  const Eigen::Vector3d pv = p.cross(v);
  for (int a = 0; a < 3; ++a) {
    sums[21 + a] += pv(a);
    sums[24 + a] += v(a);
  }
}

/// A 3-vector residual d = T s - q with Jacobian J_d = [-[p]x, I] (p = T s) and information matrix W (the weight
/// already folded in): H += J_d^T W J_d, b += J_d^T W d, cost += d^T W d / 2.
inline void add_point_residual(double* sums, const Eigen::Vector3d& p, const Eigen::Vector3d& d,
                               const Eigen::Matrix3d& W) {
  add_point_information(sums, p, W);
  const Eigen::Vector3d Wd = W * d;
  add_point_gradient(sums, p, Wd);
  sums[27] += 0.5 * d.dot(Wd);
  sums[28] += 3;
  sums[29] += 1;
}

inline void to_linear_system(const double* sums, LinearSystem& system) {
  int k = 0;
  for (int a = 0; a < 6; ++a) {
    for (int c = a; c < 6; ++c) {
      system.H(a, c) = sums[k];
      system.H(c, a) = sums[k];
      ++k;
    }
    system.b(a) = sums[21 + a];
  }
  system.cost = sums[27];
  system.num_residuals = sums[28];
  system.num_pairs = static_cast<std::size_t>(sums[29]);
}

}  // namespace recal::detail
