#include "recal/core/ray_table.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <mutex>
#include <string>
#include <utility>

#include "recal/core/error.hpp"

namespace recal {

RayTable::RayTable() : rays_(std::make_shared<const Rays>()) {}

RayTable::RayTable(const Intrinsics& intrinsics, std::vector<float> x, std::vector<float> y) : intrinsics_(intrinsics) {
  intrinsics.validate("ray table");
  const std::size_t n = static_cast<std::size_t>(intrinsics.width) * static_cast<std::size_t>(intrinsics.height);
  if (x.size() != n || y.size() != n) {
    throw Error("ray table: " + std::to_string(x.size()) + " and " + std::to_string(y.size()) +
                " rays given for a " + std::to_string(intrinsics.width) + "x" + std::to_string(intrinsics.height) +
                " camera");
  }
  rays_ = std::make_shared<const Rays>(Rays{std::move(x), std::move(y)});
}

RayTable::RayTable(const Intrinsics& intrinsics) : intrinsics_(intrinsics) {
  intrinsics.validate("ray table");
  // The tables alive now, by camera; expired entries are dropped on the way (a process holds a handful of cameras).
  static std::mutex mutex;
  static std::vector<std::pair<Intrinsics, std::weak_ptr<const Rays>>> alive;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    alive.erase(std::remove_if(alive.begin(), alive.end(), [](const auto& e) { return e.second.expired(); }),
                alive.end());
    for (const auto& [camera, rays] : alive) {
      if (camera == intrinsics) {
        rays_ = rays.lock();
        if (rays_) return;
      }
    }
  }
  rays_ = compute(intrinsics);
  const std::lock_guard<std::mutex> lock(mutex);
  alive.emplace_back(intrinsics, rays_);
}

std::shared_ptr<const RayTable::Rays> RayTable::compute(const Intrinsics& intrinsics) {
  auto table = std::make_shared<Rays>();
  const std::size_t pixels = static_cast<std::size_t>(intrinsics.width) * static_cast<std::size_t>(intrinsics.height);
  table->x.resize(pixels);
  table->y.resize(pixels);
  // The undistorted point of a pixel moves smoothly along a row: each starts from the straight-line extrapolation
  // of its two left neighbours (about 1e-6 off) and is finished by chord steps with the Jacobian of the pixel
  // before it (Kelley 1995, sec. 5.4: linear convergence at the rate |J_previous^-1 J - 1|, about 1e-3 here), each
  // one forward evaluation instead of Newton's five; the residual tolerance is Distortion::undistort's. The first
  // two pixels of a row, and any pixel the chord does not finish in kChordSteps, go through undistort itself; the
  // Jacobian is renewed every kJacobianEvery pixels.
  const Distortion& d = intrinsics.distortion;
  constexpr int kChordSteps = 6;
  constexpr int kJacobianEvery = 16;  // pixels: keeps the chord's rate near 1e-3 across the row
  constexpr double kTolerance2 = 1e-26;  // squared residual, as in Distortion::undistort
  const bool rational = d.k4 != 0 || d.k5 != 0 || d.k6 != 0;
  auto distort = [&d, rational](const Eigen::Vector2d& at) {  // Distortion::distort, inlined
    double x = at.x(), y = at.y();
    distort_in_place(d, rational, x, y);
    return Eigen::Vector2d(x, y);
  };
  auto jacobian = [&distort](const Eigen::Vector2d& at) {
    constexpr double h = 1e-7;
    Eigen::Matrix2d J;
    J.col(0) = (distort(at + Eigen::Vector2d(h, 0)) - distort(at - Eigen::Vector2d(h, 0))) / (2 * h);
    J.col(1) = (distort(at + Eigen::Vector2d(0, h)) - distort(at - Eigen::Vector2d(0, h))) / (2 * h);
    return J;
  };
  const bool ideal = d.is_zero();
  for (int v = 0; v < intrinsics.height; ++v) {
    Eigen::Vector2d before = Eigen::Vector2d::Zero(), previous = Eigen::Vector2d::Zero();
    Eigen::Matrix2d J_inverse = Eigen::Matrix2d::Identity();
    for (int u = 0; u < intrinsics.width; ++u) {
      const Eigen::Vector2d distorted((u - intrinsics.cx) / intrinsics.fx, (v - intrinsics.cy) / intrinsics.fy);
      Eigen::Vector2d n = distorted;
      bool done = ideal;
      if (!ideal && u >= 2) {
        n = 2 * previous - before;
        for (int step = 0; step < kChordSteps && !done; ++step) {
          const Eigen::Vector2d r = distort(n) - distorted;
          done = r.squaredNorm() < kTolerance2;
          if (!done) n -= J_inverse * r;
        }
      }
      if (!done) n = d.undistort(distorted);
      if (!ideal && (!done || u % kJacobianEvery == 0)) J_inverse = jacobian(n).inverse();
      before = previous;
      previous = n;
      const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(intrinsics.width) +
                            static_cast<std::size_t>(u);
      table->x[i] = static_cast<float>(n.x());
      table->y[i] = static_cast<float>(n.y());
    }
  }
  return table;
}

Eigen::Vector3f RayTable::ray_bilinear(double u, double v) const {
  const double uc = std::clamp(u, 0.0, static_cast<double>(width() - 1));
  const double vc = std::clamp(v, 0.0, static_cast<double>(height() - 1));
  const int u0 = std::min(static_cast<int>(std::floor(uc)), width() - 2 < 0 ? 0 : width() - 2);
  const int v0 = std::min(static_cast<int>(std::floor(vc)), height() - 2 < 0 ? 0 : height() - 2);
  const int u1 = std::min(u0 + 1, width() - 1), v1 = std::min(v0 + 1, height() - 1);
  const float a = static_cast<float>(uc - u0), b = static_cast<float>(vc - v0);
  const Eigen::Vector3f top = (1 - a) * ray(u0, v0) + a * ray(u1, v0);
  const Eigen::Vector3f bottom = (1 - a) * ray(u0, v1) + a * ray(u1, v1);
  return (1 - b) * top + b * bottom;
}

}  // namespace recal
