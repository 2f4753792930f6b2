#include "recal/registration/engine/projective_associator.hpp"

#include <cmath>
#include <limits>

#include "block_reduction.hpp"
#include "projective_kernel.hpp"
#include "recal/core/error.hpp"

namespace recal {

ProjectiveTargetRows::ProjectiveTargetRows(std::shared_ptr<const RegistrationCloud> target,
                                           const Eigen::Isometry3d& T_camera_target)
    : target_(std::move(target)), T_camera_target_(T_camera_target) {
  Eigen::Isometry3d T_camera_centred = T_camera_target;
  T_camera_centred.translate(target_->centre);
  rows_.assign(4 * target_->size(), 0.0f);
  for (std::size_t j = 0; j < target_->size(); ++j) {
    const Eigen::Vector3d q = T_camera_centred * target_->point(j);  // NaN stays NaN
    rows_[4 * j] = static_cast<float>(q.x());
    rows_[4 * j + 1] = static_cast<float>(q.y());
    rows_[4 * j + 2] = static_cast<float>(q.z());
  }
}

bool ProjectiveTargetRows::made_for(const RegistrationCloud& target, const Eigen::Isometry3d& T_camera_target) const {
  return &target == target_.get() && T_camera_target.matrix() == T_camera_target_.matrix();
}

ProjectiveAssociator::ProjectiveAssociator(const RegistrationProblem& problem,
                                           const ProjectiveAssociationOptions& options,
                                           std::shared_ptr<const ProjectiveTargetRows> rows)
    : problem_(problem), options_(options), rows_(std::move(rows)) {
  options_.intrinsics.validate("projective association");
  const RegistrationCloud& target = problem.target();
  if (!target.grid()) {
    throw Error("projective association needs the target as a pixel grid (an organized cloud, target_grid set)",
                ErrorKind::kUsage);
  }
  if (target.width != static_cast<std::size_t>(options_.intrinsics.width) ||
      target.height != static_cast<std::size_t>(options_.intrinsics.height)) {
    throw Error("projective association: the target grid is " + std::to_string(target.width) + "x" +
                    std::to_string(target.height) + " but the intrinsics are " +
                    std::to_string(options_.intrinsics.width) + "x" + std::to_string(options_.intrinsics.height),
                ErrorKind::kUsage);
  }
  if (options_.window_radius_px < 0) throw Error("projective association: negative window radius", ErrorKind::kUsage);
  if (rows_ == nullptr || !rows_->made_for(target, options_.T_camera_target)) {
    rows_ = std::make_shared<const ProjectiveTargetRows>(problem.shared_target(), options_.T_camera_target);
  }
}

void ProjectiveAssociator::associate(const Eigen::Isometry3d& T_centred, int num_threads, Correspondences& out) const {
  const RegistrationCloud& source = problem_.source();
  const RegistrationCloud& target = problem_.target();
  out.resize(source.size());

  // Centred source -> centred target (for distances) and -> target camera (for the projection).
  Eigen::Isometry3d T_camera_centred = options_.T_camera_target;
  T_camera_centred.translate(target.centre);
  const Eigen::Isometry3d T_camera_source = T_camera_centred * T_centred;
  const Eigen::Matrix3f R = T_centred.linear().cast<float>();
  const Eigen::Vector3f t = T_centred.translation().cast<float>();
  const Eigen::Matrix3f Rc = T_camera_source.linear().cast<float>();
  const Eigen::Vector3f tc = T_camera_source.translation().cast<float>();

  const Intrinsics& K = options_.intrinsics;
  const bool distorted = !K.distortion.is_zero();
  const float fx = static_cast<float>(K.fx), fy = static_cast<float>(K.fy);
  const float cx = static_cast<float>(K.cx), cy = static_cast<float>(K.cy);
  const int width = K.width, height = K.height;
  const float u_max = static_cast<float>(width) - 0.5f, v_max = static_cast<float>(height) - 0.5f;
  const double max_d = options_.max_distance_m;
  const float max_sq = max_d > 0 && std::isfinite(max_d) ? static_cast<float>(max_d * max_d)
                                                          : std::numeric_limits<float>::infinity();
  const int r = options_.window_radius_px;
  const float* tx = target.x.data();
  const float* ty = target.y.data();
  const float* tz = target.z.data();

  if (r == 0) {
    // The fast path: the vectorised kernel (projective_kernel.cpp) does exactly the loop below for radius 0.
    detail::ProjectiveKernelInput in{};
    in.sx = source.x.data(), in.sy = source.y.data(), in.sz = source.z.data();
    in.target_points = rows_->data();
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) in.Rc[3 * a + b] = Rc(a, b);
      in.tc[a] = tc(a);
    }
    in.fx = fx, in.fy = fy, in.cx = cx, in.cy = cy;
    in.distorted = distorted;
    in.distortion = DistortionF(K.distortion);
    in.width = width, in.height = height;
    in.max_distance_sq = max_sq;
    detail::for_each_block(source.size(), num_threads, [&](std::size_t begin, std::size_t end) {
      detail::projective_block(in, begin, end, out.target.data(), out.distance_sq.data());
    });
    return;
  }

  detail::for_each_block(source.size(), num_threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const Eigen::Vector3f s(source.x[i], source.y[i], source.z[i]);
      const Eigen::Vector3f pc = Rc * s + tc;
      std::uint32_t best = kNoMatch;
      float best_sq = max_sq;
      if (pc.z() > 0) {
        float u, v;
        if (distorted) {
          const Eigen::Vector2d d = K.distortion.distort(Eigen::Vector2d(pc.x() / pc.z(), pc.y() / pc.z()));
          u = static_cast<float>(K.fx * d.x() + K.cx);
          v = static_cast<float>(K.fy * d.y() + K.cy);
        } else {
          const float inv_z = 1.0f / pc.z();
          u = fx * pc.x() * inv_z + cx;
          v = fy * pc.y() * inv_z + cy;
        }
        // Pixel (0, 0) covers [-0.5, 0.5)^2; inside the image u + 0.5 > 0, so truncation rounds correctly.
        if (u > -0.5f && v > -0.5f && u < u_max && v < v_max) {
          const int uc = static_cast<int>(u + 0.5f), vc = static_cast<int>(v + 0.5f);
          const Eigen::Vector3f p = R * s + t;
          if (r == 0) {
            const std::size_t j = static_cast<std::size_t>(vc) * static_cast<std::size_t>(width) +
                                  static_cast<std::size_t>(uc);
            const float dx = p.x() - tx[j], dy = p.y() - ty[j], dz = p.z() - tz[j];
            const float d_sq = dx * dx + dy * dy + dz * dz;  // NaN (no target point) fails the test
            if (d_sq <= best_sq) {
              best = static_cast<std::uint32_t>(j);
              best_sq = d_sq;
            }
          } else {
            for (int vv = std::max(0, vc - r); vv <= std::min(height - 1, vc + r); ++vv) {
              for (int uu = std::max(0, uc - r); uu <= std::min(width - 1, uc + r); ++uu) {
                const std::size_t j = static_cast<std::size_t>(vv) * static_cast<std::size_t>(width) +
                                      static_cast<std::size_t>(uu);
                const float dx = p.x() - tx[j], dy = p.y() - ty[j], dz = p.z() - tz[j];
                const float d_sq = dx * dx + dy * dy + dz * dz;
                if (d_sq < best_sq || (d_sq == best_sq && best == kNoMatch)) {
                  best = static_cast<std::uint32_t>(j);
                  best_sq = d_sq;
                }
              }
            }
          }
        }
      }
      out.target[i] = best;
      out.distance_sq[i] = best == kNoMatch ? 0.0f : best_sq;
    }
  });
}

}  // namespace recal
