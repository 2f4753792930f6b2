// recal's methods in the peer comparison: register_clouds with num_threads = 1, kd-tree association on the
// unorganized clouds, and projective association on the organized frames where the case has them.
#include "peer_method.hpp"

#include <algorithm>

#include "recal/registration/registration.hpp"

namespace recal::peers {
namespace {

class RecalMethod final : public PeerMethod {
 public:
  /// `coarse_to_fine`: NDT over the case's ndt_coarse_to_fine_m cells instead of its one ndt_resolution_m.
  RecalMethod(RegistrationMethod method, AssociationKind association, bool coarse_to_fine = false)
      : method_(method), association_(association), coarse_to_fine_(coarse_to_fine) {}

  std::string library() const override { return "recal"; }
  std::string name() const override {
    if (coarse_to_fine_) return "register_clouds ndt, coarse to fine";
    if (method_ == RegistrationMethod::kNdt) return "register_clouds ndt";
    return "register_clouds " + to_string(method_) +
           (association_ == AssociationKind::kProjective ? " (projective)" : " (kd-tree)");
  }
  std::string counterpart() const override { return to_string(method_); }
  bool reference() const override { return association_ == AssociationKind::kKdTree && !coarse_to_fine_; }
  bool applies(const PeerCase& peer_case) const override {
    if (coarse_to_fine_) return !peer_case.ndt_coarse_to_fine_m.empty();
    return association_ == AssociationKind::kKdTree || peer_case.target_intrinsics.has_value();
  }
  void prepare(const PeerCase&) override {}

  PeerRun run(const PeerCase& peer_case, const RunBudget& budget) override {
    RegistrationSettings settings;
    settings.method = method_;
    settings.association = association_;
    settings.max_correspondence_distance_m = peer_case.max_correspondence_distance_m;
    settings.num_threads = 1;
    settings.criteria.max_iterations = budget.max_iterations;
    if (budget.fixed) {
      settings.criteria.translation_epsilon_m.reset();
      settings.criteria.rotation_epsilon_deg.reset();
    } else {
      settings.criteria.translation_epsilon_m = budget.translation_epsilon_m;
      settings.criteria.rotation_epsilon_deg = budget.rotation_epsilon_deg;
    }
    // NDT as PCL's NormalDistributionsTransform is configured (see pcl_methods.cpp): same cell edge, outlier
    // ratio, minimum points per cell and covariance conditioning. The step bound is recal's default (2 cm of data
    // displacement); PCL's 0.1 bounds the norm of its (translation [m], Euler angles [rad]) update.
    settings.ndt.resolution_m = peer_case.ndt_resolution_m;
    settings.ndt.outlier_ratio = 0.55;
    settings.ndt.min_points_per_voxel = 6;
    settings.ndt.min_eigenvalue_ratio = 0.01;
    if (coarse_to_fine_) {
      // As recal's tests run the sparse bunny: 2 cm cells hold a Gaussian from 3 points. The iteration budget is
      // shared out over the levels.
      settings.ndt.min_points_per_voxel = 3;
      const int levels = static_cast<int>(peer_case.ndt_coarse_to_fine_m.size());
      for (double cell_m : peer_case.ndt_coarse_to_fine_m) {
        settings.schedule.push_back(
            ScheduleLevel(0, std::nullopt, std::max(1, budget.max_iterations / levels), cell_m));
      }
    }
    const bool projective = association_ == AssociationKind::kProjective;
    if (projective) settings.target_intrinsics = peer_case.target_intrinsics;
    const PointCloud& source = projective ? peer_case.organized_source : peer_case.source;
    const PointCloud& target = projective ? peer_case.organized_target : peer_case.target;

    PeerRun run;
    const CallTimer timer;
    const RegistrationResult result = register_clouds(source, target, settings, peer_case.initial_T_target_source);
    timer.stop(run);
    run.T_target_source = result.T_target_source;
    run.iterations = result.iterations;
    return run;
  }

 private:
  RegistrationMethod method_;
  AssociationKind association_;
  bool coarse_to_fine_;
};

}  // namespace

PeerMethods make_recal_methods() {
  PeerMethods methods;
  for (RegistrationMethod method : {RegistrationMethod::kIcp, RegistrationMethod::kNicp, RegistrationMethod::kGicp,
                                    RegistrationMethod::kNdt, RegistrationMethod::kSymmetric}) {
    methods.push_back(std::make_unique<RecalMethod>(method, AssociationKind::kKdTree));
  }
  for (RegistrationMethod method : {RegistrationMethod::kNicp, RegistrationMethod::kGicp}) {
    methods.push_back(std::make_unique<RecalMethod>(method, AssociationKind::kProjective));
  }
  methods.push_back(std::make_unique<RecalMethod>(RegistrationMethod::kNdt, AssociationKind::kKdTree, true));
  return methods;
}

}  // namespace recal::peers
