#include "recal/lab/study_parameters.hpp"

#include <cmath>
#include <limits>

namespace recal::experiments {
namespace {

// Every criterion off except the relative transformation and the iteration budget (see the header).
RegistrationSettings study_settings(RegistrationMethod method, double squared_translation_epsilon_m2,
                                    double rotation_epsilon_deg, int max_iterations, double max_distance_m) {
  RegistrationSettings s;
  s.method = method;
  s.association = AssociationKind::kKdTree;
  s.max_correspondence_distance_m = max_distance_m;
  s.rejection = RejectionSettings{};
  s.kernel.clear();
  s.criteria = ConvergenceCriteria{};
  s.criteria.max_iterations = max_iterations;
  s.criteria.translation_epsilon_m = std::sqrt(squared_translation_epsilon_m2);
  s.criteria.rotation_epsilon_deg = rotation_epsilon_deg;
  s.criteria.absolute_mse_m2.reset();
  s.criteria.relative_mse.reset();
  s.criteria.max_similar_iterations.reset();
  s.criteria.cycle_iterations.reset();
  s.criteria.max_translation_from_initial_m.reset();
  s.criteria.max_rotation_from_initial_deg.reset();
  s.ndt.divergence_extent_fraction.reset();  // PCL's NDT has no divergence guard
  s.ndt.divergence_rotation_deg.reset();
  s.num_threads = 1;
  return s;
}

}  // namespace

RegistrationSettings study_bunny_settings(RegistrationMethod method) {
  RegistrationSettings s = study_settings(method, 1e-7, 0.5, 1000, std::numeric_limits<double>::infinity());
  if (method == RegistrationMethod::kNdt) {
    s.ndt.resolution_m = 0.03;
    s.ndt.search_neighbours = false;
    for (double cell_m : {0.2, 0.1, 0.03}) {
      ScheduleLevel level;
      level.ndt_resolution_m = cell_m;
      s.schedule.push_back(level);
    }
  }
  return s;
}

RegistrationSettings study_workcell_settings(RegistrationMethod method) {
  return study_settings(method, 1e-7, 0.1, 100, 0.5);
}

RegistrationSettings study_keypoint_settings(RegistrationMethod method) {
  return study_settings(method, 1e-8, 0.1, 100, 0.5);
}

}  // namespace recal::experiments
