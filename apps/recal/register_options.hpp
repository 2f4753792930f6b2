#pragma once
// The flags of `recal register`, their defaults those of a default-constructed RegistrationSettings except where a
// comment says why the command differs (tests/cli/cli_defaults_test.cpp compares them).

#include <optional>
#include <string>
#include <vector>

#include "recal/registration/registration.hpp"
#include "recal/registration/robust_kernel.hpp"

namespace recal::cli {

struct RegisterOptions {
  std::string source, target;
  std::optional<int> source_frame, target_frame;  // recordings: frame index (default: the first)
  std::string method = to_string(RegistrationSettings{}.method);
  std::string association = to_string(RegistrationSettings{}.association);
  std::string calibration;  // target camera for projective association of point cloud files
  std::string init;
  bool global = false;
  std::string global_voxel = "auto";  // or a scale [m]
  double max_distance_m = RegistrationSettings{}.max_correspondence_distance_m;
  int max_iterations = ConvergenceCriteria{}.max_iterations;
  double voxel_m = 0;  // no schedule: RegistrationSettings{}.schedule is empty
  std::string kernel = robust_kernel_names().front();  // "none", as the library's empty kernel
  /// With a kernel chosen on the command line and no scale, the scale follows the data (3 robust sigmas): a person
  /// registering two clouds rarely knows their residuals' scale, which the library's fixed default needs.
  std::string kernel_scale = "adaptive";
  std::vector<std::string> rejectors;
  bool mutual = RegistrationSettings{}.mutual;
  std::vector<double> ndt_resolutions_m = {NdtOptions{}.resolution_m};  // several: coarse-to-fine levels, in order
  int ndt_min_points = NdtOptions{}.min_points_per_voxel;
  double ndt_step_m = NdtOptions{}.step_size_m;
  double translation_epsilon_m = ConvergenceCriteria{}.translation_epsilon_m.value_or(0);
  double rotation_epsilon_deg = ConvergenceCriteria{}.rotation_epsilon_deg.value_or(0);
  /// 0: off, as in the library. The command stops a run that creeps along a direction its data pins finer than
  /// the epsilons (registration/convergence.hpp explains the criterion and this choice).
  double step_epsilon_sigma = 0.1;
  int threads = RegistrationSettings{}.num_threads;
  bool trace = RegistrationSettings{}.keep_trace;
  bool json = false;
};

}  // namespace recal::cli
