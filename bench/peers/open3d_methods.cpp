// Open3D 0.16's legacy registration pipelines in the peer comparison. They parallelise with OpenMP; the program
// runs with OMP_NUM_THREADS=1 and omp_set_num_threads(1) (main.cpp), so they run on one thread.
//
// Timed: the RegistrationICP / RegistrationGeneralizedICP call (it builds the target k-d tree and copies the
// clouds). Not timed: converting the clouds into open3d::geometry::PointCloud (points, normals, covariances).
#include <open3d/geometry/PointCloud.h>
#include <open3d/pipelines/registration/GeneralizedICP.h>
#include <open3d/pipelines/registration/Registration.h>
#include <open3d/pipelines/registration/TransformationEstimation.h>
#include <open3d/utility/Logging.h>

#include "peer_method.hpp"
#include "recal/core/pose.hpp"

namespace recal::peers {
namespace {

namespace reg = open3d::pipelines::registration;

open3d::geometry::PointCloud to_open3d(const PointCloud& cloud) {
  open3d::geometry::PointCloud out;
  out.points_.reserve(cloud.size());
  out.normals_.reserve(cloud.size());
  out.covariances_.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    out.points_.push_back(cloud.points[i].cast<double>());
    out.normals_.push_back(cloud.normals[i].cast<double>());
    out.covariances_.push_back(cloud.covariances[i].cast<double>());
  }
  return out;
}

// Open3D stops when both the fitness and the inlier RMSE change by less than their thresholds between two
// iterations; it has no test on the size of the update. Fixed budget: thresholds of 0 never hold (strict <).
// Otherwise Open3D's defaults (1e-6 each).
reg::ICPConvergenceCriteria criteria(const RunBudget& budget) {
  if (budget.fixed) return reg::ICPConvergenceCriteria(0.0, 0.0, budget.max_iterations);
  return reg::ICPConvergenceCriteria(1e-6, 1e-6, budget.max_iterations);
}

enum class Open3dKind { kPointToPoint, kPointToPlane, kGeneralized };

class Open3dMethod final : public PeerMethod {
 public:
  explicit Open3dMethod(Open3dKind kind) : kind_(kind) {}
  std::string library() const override { return "Open3D"; }
  std::string name() const override {
    switch (kind_) {
      case Open3dKind::kPointToPoint: return "RegistrationICP point-to-point";
      case Open3dKind::kPointToPlane: return "RegistrationICP point-to-plane";
      case Open3dKind::kGeneralized: return "RegistrationGeneralizedICP";
    }
    return "";
  }
  std::string counterpart() const override {
    switch (kind_) {
      case Open3dKind::kPointToPoint: return "icp";
      case Open3dKind::kPointToPlane: return "nicp";
      case Open3dKind::kGeneralized: return "gicp";
    }
    return "";
  }
  void prepare(const PeerCase& peer_case) override {
    source_ = to_open3d(peer_case.source);
    target_ = to_open3d(peer_case.target);
  }
  PeerRun run(const PeerCase& peer_case, const RunBudget& budget) override {
    PeerRun run;
    const CallTimer timer;
    const reg::RegistrationResult result = call(peer_case, budget);
    timer.stop(run);
    run.T_target_source.linear() = nearest_rotation(result.transformation_.topLeftCorner<3, 3>());
    run.T_target_source.translation() = result.transformation_.topRightCorner<3, 1>();
    if (budget.fixed) run.iterations = budget.max_iterations;
    return run;
  }
  // Open3D reports no iteration count; it logs one debug line per iteration, which an untimed run counts.
  int count_iterations(const PeerCase& peer_case, const RunBudget& budget) override {
    auto& logger = open3d::utility::Logger::GetInstance();
    int lines = 0;
    logger.SetPrintFunction([&lines](const std::string& line) {
      if (line.find("ICP Iteration #") != std::string::npos) ++lines;
    });
    logger.SetVerbosityLevel(open3d::utility::VerbosityLevel::Debug);
    call(peer_case, budget);
    logger.SetVerbosityLevel(open3d::utility::VerbosityLevel::Warning);
    logger.ResetPrintFunction();
    return lines;
  }

 private:
  reg::RegistrationResult call(const PeerCase& peer_case, const RunBudget& budget) const {
    const double gate = peer_case.max_correspondence_distance_m;
    const Eigen::Matrix4d init = peer_case.initial_T_target_source.matrix();
    switch (kind_) {
      case Open3dKind::kPointToPoint:
        return reg::RegistrationICP(source_, target_, gate, init, reg::TransformationEstimationPointToPoint(false),
                                    criteria(budget));
      case Open3dKind::kPointToPlane:
        return reg::RegistrationICP(source_, target_, gate, init, reg::TransformationEstimationPointToPlane(),
                                    criteria(budget));
      case Open3dKind::kGeneralized:
        // epsilon 1e-3 as the covariances in the case; they are given, so Open3D uses them as they are.
        return reg::RegistrationGeneralizedICP(source_, target_, gate, init,
                                               reg::TransformationEstimationForGeneralizedICP(1e-3),
                                               criteria(budget));
    }
    return {};
  }

  Open3dKind kind_;
  open3d::geometry::PointCloud source_, target_;
};

}  // namespace

PeerMethods make_open3d_methods() {
  PeerMethods methods;
  for (Open3dKind kind : {Open3dKind::kPointToPoint, Open3dKind::kPointToPlane, Open3dKind::kGeneralized}) {
    methods.push_back(std::make_unique<Open3dMethod>(kind));
  }
  return methods;
}

}  // namespace recal::peers
