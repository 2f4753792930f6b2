#pragma once
// Which motions the data pins down: an eigen-analysis of the 6x6 information matrix H of the final pairs
// (Gelfand et al. 2003, "Geometrically stable sampling for the ICP algorithm"; Zhang et al. 2016 for degeneracy in
// registration).
//
// H is scale-normalised first: rotation is measured as displacement at the data's length scale L (xi_w x L [m]), so
// every entry has units of [m^-2 m^2] and the eigenvalues of S H S (S = diag(1/L, 1/L, 1/L, 1, 1, 1)) can be
// compared with each other. They are reported relative to the largest; a direction is unconstrained when its
// relative eigenvalue is below the threshold. A single plane leaves 3 (two translations in the plane, the rotation
// about its normal), a plane and one box face 1, a full work cell none.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "recal/core/pose.hpp"

namespace recal {

struct DegenerateDirection {
  double relative_eigenvalue = 0;                        ///< lambda / lambda_max
  Eigen::Vector3d rotation_axis = Eigen::Vector3d::Zero();   ///< unit, or zero when the direction is a translation
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();     ///< unit, or zero when the direction is a rotation
  double rotation_share = 0;  ///< in [0, 1]: how much of the (scale-normalised) direction is rotation
  std::string description;    ///< "translation along (0.00, 1.00, 0.00)", "rotation about ...", "screw ..."
};

struct DegeneracyReport {
  bool analysed = false;                          ///< false when there was no information matrix to analyse
  Vector6d relative_eigenvalues = Vector6d::Zero();  ///< ascending, lambda_i / lambda_max (the last is 1)
  double length_scale_m = 1.0;                    ///< L used for the normalisation [m]
  double threshold = 1e-2;                        ///< relative eigenvalue below which a direction is unconstrained
  int degenerate_dofs = 0;
  std::vector<DegenerateDirection> directions;   ///< one per unconstrained direction, translations first
  /// Condition number lambda_max / lambda_min of the normalised H (infinite when singular).
  double condition_number = 0;
};

/// Analyses H (a centred-frame Hessian: rotation about the data's centroid). Axes are those of the target frame.
DegeneracyReport analyse_degeneracy(const Matrix6d& H, double length_scale_m, double threshold = 1e-2);

}  // namespace recal
