#include "recal/core/intrinsics.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "recal/core/error.hpp"

namespace recal {

bool Distortion::is_zero() const {
  return k1 == 0 && k2 == 0 && p1 == 0 && p2 == 0 && k3 == 0 && k4 == 0 && k5 == 0 && k6 == 0;
}

bool Distortion::operator==(const Distortion& o) const {
  return k1 == o.k1 && k2 == o.k2 && p1 == o.p1 && p2 == o.p2 && k3 == o.k3 && k4 == o.k4 && k5 == o.k5 &&
         k6 == o.k6;
}

Eigen::Vector2d Distortion::distort(const Eigen::Vector2d& n) const {
  double x = n.x(), y = n.y();
  distort_in_place(*this, k4 != 0 || k5 != 0 || k6 != 0, x, y);
  return {x, y};
}

DistortionF::DistortionF(const Distortion& d)
    : k1(static_cast<float>(d.k1)),
      k2(static_cast<float>(d.k2)),
      p1(static_cast<float>(d.p1)),
      p2(static_cast<float>(d.p2)),
      k3(static_cast<float>(d.k3)),
      k4(static_cast<float>(d.k4)),
      k5(static_cast<float>(d.k5)),
      k6(static_cast<float>(d.k6)),
      rational(d.k4 != 0 || d.k5 != 0 || d.k6 != 0) {}

Eigen::Vector2d Distortion::undistort(const Eigen::Vector2d& distorted) const {
  if (is_zero()) return distorted;
  Eigen::Vector2d n = distorted;
  for (int iteration = 0; iteration < 20; ++iteration) {
    const Eigen::Vector2d r = distort(n) - distorted;
    if (r.squaredNorm() < 1e-26) break;
    // Central-difference Jacobian of the forward model; the model is smooth and cheap, and this runs only when a
    // ray table is built or a single sub-pixel ray is asked for.
    constexpr double h = 1e-7;
    Eigen::Matrix2d J;
    J.col(0) = (distort(n + Eigen::Vector2d(h, 0)) - distort(n - Eigen::Vector2d(h, 0))) / (2 * h);
    J.col(1) = (distort(n + Eigen::Vector2d(0, h)) - distort(n - Eigen::Vector2d(0, h))) / (2 * h);
    n -= J.partialPivLu().solve(r);
  }
  return n;
}

void Intrinsics::validate(const std::string& context) const {
  auto fail = [&](const std::string& what) { throw Error(context, what); };
  if (width <= 0 || height <= 0) {
    fail("camera width and height must be positive (got " + std::to_string(width) + "x" + std::to_string(height) +
         ")");
  }
  if (!std::isfinite(fx) || fx <= 0) fail("camera.fx must be positive and finite");
  if (!std::isfinite(fy) || fy <= 0) fail("camera.fy must be positive and finite");
  if (!std::isfinite(cx)) fail("camera.cx must be finite");
  if (!std::isfinite(cy)) fail("camera.cy must be finite");
  const Distortion& d = distortion;
  const double coefficients[] = {d.k1, d.k2, d.p1, d.p2, d.k3, d.k4, d.k5, d.k6};
  for (double c : coefficients) {
    if (!std::isfinite(c)) fail("camera.distortion coefficients must be finite");
  }
}

Eigen::Vector2d Intrinsics::project(const Eigen::Vector3d& p) const {
  if (distortion.is_zero()) return project_pinhole(p);  // rectified and ideal cameras: the hot path of association
  const Eigen::Vector2d d = distortion.distort(Eigen::Vector2d(p.x() / p.z(), p.y() / p.z()));
  return {fx * d.x() + cx, fy * d.y() + cy};
}

Eigen::Vector2d Intrinsics::project_pinhole(const Eigen::Vector3d& p) const {
  return {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy};
}

Eigen::Vector3d Intrinsics::unproject(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d n = distortion.undistort(Eigen::Vector2d((pixel.x() - cx) / fx, (pixel.y() - cy) / fy));
  return {n.x(), n.y(), 1.0};
}

bool Intrinsics::operator==(const Intrinsics& o) const {
  return width == o.width && height == o.height && fx == o.fx && fy == o.fy && cx == o.cx && cy == o.cy &&
         distortion == o.distortion;
}

Intrinsics Intrinsics::kinect_v2() {
  Intrinsics k;
  k.width = 512;
  k.height = 424;
  k.fx = 366.38346288148574;
  k.fy = 367.14380707081017;
  k.cx = 255.64531890330468;
  k.cy = 203.98020160452000;
  k.distortion.k1 = 0.10952761399998089;
  k.distortion.k2 = -0.31461678804886056;
  k.distortion.p1 = -0.0012613602146463686;
  k.distortion.p2 = -0.00071815538262097348;
  k.distortion.k3 = 0.12565382780717374;
  return k;
}

}  // namespace recal
