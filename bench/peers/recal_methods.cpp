// recal's methods in the peer comparison: register_clouds with num_threads = 1, kd-tree association on the
// unorganized clouds, and projective association on the organized frames where the case has them.
#include "peer_method.hpp"
#include "recal/registration/registration.hpp"

namespace recal::peers {
namespace {

class RecalMethod final : public PeerMethod {
 public:
  RecalMethod(RegistrationMethod method, AssociationKind association) : method_(method), association_(association) {}

  std::string library() const override { return "recal"; }
  std::string name() const override {
    if (method_ == RegistrationMethod::kNdt) return "register_clouds ndt";
    return "register_clouds " + to_string(method_) +
           (association_ == AssociationKind::kProjective ? " (projective)" : " (kd-tree)");
  }
  std::string counterpart() const override { return to_string(method_); }
  bool reference() const override { return association_ == AssociationKind::kKdTree; }
  bool applies(const PeerCase& peer_case) const override {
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
    // NDT as PCL's NormalDistributionsTransform is configured (see pcl_methods.cpp): same cell edge, step bound,
    // outlier ratio, minimum points per cell and covariance conditioning.
    settings.ndt.resolution_m = peer_case.ndt_resolution_m;
    settings.ndt.step_size_m = 0.1;
    settings.ndt.outlier_ratio = 0.55;
    settings.ndt.min_points_per_voxel = 6;
    settings.ndt.min_eigenvalue_ratio = 0.01;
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
  return methods;
}

}  // namespace recal::peers
