// recal register --source S --target T: registers one point cloud (or recording frame) onto another with the
// registration engine (include/recal/registration/registration.hpp), optionally after a global (FPFH + RANSAC)
// initial guess. Exit 0 when the run converged with a fully constrained pose, 1 when it ran but the result should
// not be trusted (diverged, too few pairs, degenerate, budget spent), 2 for bad input.
//
// Where each cloud was seen from decides how its normals are signed (FPFH and the symmetric model need the two
// clouds to agree): a recording frame is in its camera's frame, seen from the origin; a PCD file says so in its
// VIEWPOINT line, unless that line is PCL's default 0 0 0 1 0 0 0, which writers put there whether or not the
// sensor was at the origin (PCL's bun0.pcd carries it; its scanner was on the +z side). When both clouds have a
// viewpoint they are used; otherwise both clouds are oriented consistently, which does not depend on where they
// sit.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <vector>

#include "commands.hpp"
#include "frame_choice.hpp"
#include "register_options.hpp"
#include "recal/core/error.hpp"
#include "recal/geometry/backproject.hpp"
#include "recal/io/calibration_io.hpp"
#include "recal/io/point_cloud_io.hpp"
#include "recal/io/initial_guess.hpp"
#include "recal/io/recording.hpp"
#include "recal/registration/global_registration.hpp"
#include "recal/registration/registration.hpp"

namespace recal::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A cloud from a .pcd/.ply file, or frame `frame` of a recording directory (backprojected, camera frame).
struct LoadedCloud {
  PointCloud cloud;
  std::optional<Intrinsics> camera;        // recordings: their camera
  std::optional<Eigen::Vector3f> viewpoint;  // where it was seen from [m, its frame], when known
};

LoadedCloud load(const std::string& path, const std::optional<int>& frame, const std::string& frame_flag) {
  LoadedCloud loaded;
  if (fs::is_directory(path)) {
    const RecordingReader recording(path);
    const int index = chosen_frame(recording, frame, frame_flag);
    loaded.cloud = Backprojector(recording.calibration()).backproject(recording.read_frame(index));
    loaded.camera = recording.calibration().camera;
    loaded.viewpoint = Eigen::Vector3f::Zero();
    // Nothing to register is bad input, not a registration that failed.
    if (loaded.cloud.count_valid() == 0) throw Error(path, "frame " + std::to_string(index) + " has no valid depth");
    return loaded;
  }
  if (frame) throw Error(path, frame_flag + " was given but this is not a recording directory", ErrorKind::kUsage);
  PointCloudFileInfo info;
  loaded.cloud = read_point_cloud(path, &info);
  if (loaded.cloud.count_valid() == 0) throw Error(path, "the cloud has no valid points");
  if (info.viewpoint && info.viewpoint->matrix() != Eigen::Matrix4d::Identity()) {
    loaded.viewpoint = info.viewpoint->translation().cast<float>();
  }
  return loaded;
}

// `text` as a number, when the whole of it is one.
std::optional<double> number_in(const std::string& text) {
  std::size_t used = 0;
  double value = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used != text.size()) return std::nullopt;
  return value;
}

// "distance:0.02", "median:3", "one-to-one", "normal-angle:30", "trimmed:0.8".
void add_rejector(const std::string& spec, RejectionSettings& r) {
  const std::size_t colon = spec.find(':');
  const std::string name = spec.substr(0, colon);
  const std::string value = colon == std::string::npos ? "" : spec.substr(colon + 1);
  auto number = [&]() {
    const std::optional<double> v = number_in(value);
    if (!v) {
      throw Error("--rejector " + spec + ": '" + name + "' needs a number (" + name + ":VALUE)", ErrorKind::kUsage);
    }
    return *v;
  };
  if (name == "distance") {
    r.max_distance_m = number();
  } else if (name == "median") {
    r.median_factor = number();
  } else if (name == "one-to-one" && value.empty()) {
    r.one_to_one = true;
  } else if (name == "normal-angle") {
    r.max_normal_angle_deg = number();
  } else if (name == "trimmed") {
    r.trimmed_keep_fraction = number();
  } else {
    throw Error("--rejector " + spec + ": unknown (distance:M, median:FACTOR, one-to-one, normal-angle:DEG, trimmed:F)",
                ErrorKind::kUsage);
  }
}

// Both clouds' viewpoints, or neither: the two must be oriented by the same rule.
bool both_seen_from_known_points(const LoadedCloud& source, const LoadedCloud& target) {
  return source.viewpoint.has_value() && target.viewpoint.has_value();
}

RegistrationSettings settings_from(const RegisterOptions& o, const LoadedCloud& source, const LoadedCloud& target) {
  RegistrationSettings s;
  s.method = parse_registration_method(o.method);
  s.association = parse_association_kind(o.association);
  if (s.association == AssociationKind::kProjective) {
    if (!o.calibration.empty()) {
      s.target_intrinsics = read_calibration(o.calibration).camera;
    } else if (target.camera) {
      s.target_intrinsics = target.camera;
    } else {
      throw Error("--association projective needs the target camera: a recording target or --calibration FILE",
                  ErrorKind::kUsage);
    }
    if (!target.cloud.organized()) {
      throw Error(o.target, "--association projective needs an organized target (a recording frame or an organized "
                            "PCD)",
                  ErrorKind::kUsage);
    }
  }
  s.max_correspondence_distance_m = o.max_distance_m;
  s.mutual = o.mutual;
  s.criteria.max_iterations = o.max_iterations;
  s.criteria.translation_epsilon_m = o.translation_epsilon_m;
  s.criteria.rotation_epsilon_deg = o.rotation_epsilon_deg;
  if (o.step_epsilon_sigma > 0) s.criteria.step_epsilon_sigma = o.step_epsilon_sigma;
  s.ndt.resolution_m = o.ndt_resolutions_m.back();
  s.ndt.min_points_per_voxel = o.ndt_min_points;
  s.ndt.step_size_m = o.ndt_step_m;
  const bool ndt_levels = s.method == RegistrationMethod::kNdt && o.ndt_resolutions_m.size() > 1;
  if (o.voxel_m > 0 || ndt_levels) {
    for (std::size_t k = 0; k < (ndt_levels ? o.ndt_resolutions_m.size() : 1); ++k) {
      ScheduleLevel level;
      level.voxel_m = o.voxel_m;
      if (ndt_levels) level.ndt_resolution_m = o.ndt_resolutions_m[k];
      s.schedule.push_back(level);
    }
  }
  s.kernel = o.kernel;
  if (o.kernel_scale == "adaptive") {
    s.kernel_scale.adaptive = true;
  } else {
    try {
      s.kernel_scale.value = std::stod(o.kernel_scale);
    } catch (const std::exception&) {
      throw Error("--kernel-scale must be a number or 'adaptive' (got '" + o.kernel_scale + "')", ErrorKind::kUsage);
    }
  }
  for (const std::string& spec : o.rejectors) add_rejector(spec, s.rejection);
  s.num_threads = o.threads;
  s.normals.num_threads = o.threads;
  // The engine orients the normals it estimates towards the origin of each cloud's frame: right for two camera
  // frames, wrong for anything else.
  const bool both_cameras_at_origin = both_seen_from_known_points(source, target) && source.viewpoint->isZero() &&
                                      target.viewpoint->isZero();
  if (!both_cameras_at_origin) s.normals.orientation = NormalOrientation::kConsistent;
  s.keep_trace = o.trace;
  s.validate();
  return s;
}

json matrix_json(const Eigen::MatrixXd& M) {
  json rows = json::array();
  for (Eigen::Index r = 0; r < M.rows(); ++r) {
    json row = json::array();
    for (Eigen::Index c = 0; c < M.cols(); ++c) row.push_back(M(r, c));
    rows.push_back(row);
  }
  return rows;
}

json result_json(const RegisterOptions& o, const RegistrationResult& r, double time_ms,
                 const std::optional<GlobalRegistrationResult>& global) {
  json directions = json::array();
  for (const DegenerateDirection& d : r.degeneracy.directions) {
    directions.push_back({{"description", d.description},
                          {"relative_eigenvalue", d.relative_eigenvalue},
                          {"rotation_share", d.rotation_share},
                          {"rotation_axis", {d.rotation_axis.x(), d.rotation_axis.y(), d.rotation_axis.z()}},
                          {"translation", {d.translation.x(), d.translation.y(), d.translation.z()}}});
  }
  json j = {{"source", o.source},
            {"target", o.target},
            {"method", o.method},
            {"T_target_source", matrix_json(r.T_target_source.matrix())},
            {"status", to_string(r.status)},
            {"criterion", to_string(r.criterion)},
            {"iterations", r.iterations},
            {"num_source_points", r.num_source_points},
            {"num_correspondences", r.num_correspondences},
            {"num_inliers", r.num_inliers},
            {"fitness", r.fitness},
            {"inlier_rmse_m", r.inlier_rmse_m},
            {"mse_m2", r.mse_m2},
            {"covariance_6x6", matrix_json(r.covariance)},
            {"hessian_6x6", matrix_json(r.hessian)},
            {"degenerate_dofs", r.degeneracy.degenerate_dofs},
            {"degeneracy",
             {{"relative_eigenvalues", std::vector<double>(r.degeneracy.relative_eigenvalues.data(),
                                                           r.degeneracy.relative_eigenvalues.data() + 6)},
              {"threshold", r.degeneracy.threshold},
              {"directions", directions}}},
            {"time_ms", time_ms}};
  if (global) {
    j["global"] = {{"status", to_string(global->status)},
                   {"voxel_m", global->voxel_m},
                   {"T_target_source", matrix_json(global->T_target_source.matrix())},
                   {"fitness", global->fitness},
                   {"num_matches", global->num_matches},
                   {"num_inliers", global->num_inliers}};
  }
  if (o.trace) {
    json trace = json::array();
    for (const IterationRecord& t : r.trace) {
      trace.push_back({{"level", t.level},
                       {"iteration", t.iteration},
                       {"num_correspondences", t.num_correspondences},
                       {"num_inliers", t.num_inliers},
                       {"mse_m2", t.mse_m2},
                       {"cost", t.cost},
                       {"step_translation_m", t.step_translation_m},
                       {"step_rotation_deg", t.step_rotation_deg},
                       {"step_sigma", t.step_sigma}});
    }
    j["trace"] = trace;
  }
  return j;
}

void print_text(const RegistrationResult& r, double time_ms) {
  const Eigen::Matrix4d& M = r.T_target_source.matrix();
  std::printf("status: %s (%s) after %d iterations, %.1f ms\n", to_string(r.status).c_str(),
              to_string(r.criterion).c_str(), r.iterations, time_ms);
  std::printf("T_target_source:\n");
  for (int row = 0; row < 4; ++row) {
    std::printf("  %12.8f %12.8f %12.8f %12.8f\n", M(row, 0), M(row, 1), M(row, 2), M(row, 3));
  }
  std::printf("translation %.4f m, rotation %.3f deg\n", r.T_target_source.translation().norm(),
              rad_to_deg(rotation_angle_rad(r.T_target_source)));
  std::printf("pairs %zu of %zu source points, inliers %zu, fitness %.3f, inlier RMSE %.2f mm, MSE %.3g m^2\n",
              r.num_correspondences, r.num_source_points, r.num_inliers, r.fitness, 1000 * r.inlier_rmse_m, r.mse_m2);
  const Vector6d sigma = r.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  std::printf("1-sigma: rotation %.3f %.3f %.3f deg, translation %.2f %.2f %.2f mm\n", rad_to_deg(sigma(0)),
              rad_to_deg(sigma(1)), rad_to_deg(sigma(2)), 1000 * sigma(3), 1000 * sigma(4), 1000 * sigma(5));
  std::printf("unconstrained directions: %d\n", r.degeneracy.degenerate_dofs);
  for (const DegenerateDirection& d : r.degeneracy.directions) std::printf("  %s\n", d.description.c_str());
}

// --global-voxel: "auto" (GlobalRegistrationOptions::kAutoVoxel) or a positive scale [m].
float global_voxel_m(const std::string& text) {
  if (text == "auto") return GlobalRegistrationOptions::kAutoVoxel;
  const std::optional<double> value = number_in(text);
  if (!value || !(*value > 0) || !std::isfinite(*value)) {
    throw Error("--global-voxel must be 'auto' or a positive scale in metres (got '" + text + "')", ErrorKind::kUsage);
  }
  return static_cast<float>(*value);
}

int run(const RegisterOptions& o) {
  const float voxel = global_voxel_m(o.global_voxel);
  const LoadedCloud source = load(o.source, o.source_frame, "--source-frame");
  const LoadedCloud target = load(o.target, o.target_frame, "--target-frame");
  const RegistrationSettings settings = settings_from(o, source, target);
  Eigen::Isometry3d initial =
      o.init.empty() ? Eigen::Isometry3d::Identity() : read_initial_guess(o.init, "T_target_source");

  const auto start = std::chrono::steady_clock::now();
  std::optional<GlobalRegistrationResult> global;
  if (o.global) {
    GlobalRegistrationOptions g;
    g.voxel_m = voxel;
    if (both_seen_from_known_points(source, target)) {
      g.source_viewpoint = source.viewpoint;
      g.target_viewpoint = target.viewpoint;
    }
    g.num_threads = o.threads;
    global = register_global(source.cloud, target.cloud, g);
    if (global->success()) initial = global->T_target_source;
  }
  const RegistrationResult result = register_clouds(source.cloud, target.cloud, settings, initial);
  const double time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

  if (o.json) {
    print_json(result_json(o, result, time_ms, global));
  } else {
    if (global) {
      std::printf("global registration: %s at a %.1f mm scale\n", to_string(global->status), 1000 * global->voxel_m);
    }
    print_text(result, time_ms);
  }
  return result.ok() ? kExitSuccess : kExitRejected;
}

}  // namespace

Command add_register_command(CLI::App& parent) {
  auto options = std::make_shared<RegisterOptions>();
  Command command;
  command.app = parent.add_subcommand(
      "register",
      "Register a source cloud onto a target cloud (PCD/PLY files or recording frames) and print T_target_source.\n"
      "Exit 0: converged and fully constrained; 1: computed but not to be trusted; 2: bad input.");
  CLI::App& app = *command.app;
  app.add_option("--source", options->source, "Source: .pcd/.ply file or recording directory")->required();
  app.add_option("--target", options->target, "Target: .pcd/.ply file or recording directory")->required();
  add_frame_option(app, "--source-frame", options->source_frame, "Recording source: frame index (default: the first)");
  add_frame_option(app, "--target-frame", options->target_frame, "Recording target: frame index (default: the first)");
  app.add_option("--method", options->method, "Residual model")
      ->check(CLI::IsMember(registration_method_names()))
      ->capture_default_str();
  app.add_option("--association", options->association, "Correspondence search (projective: organized target)")
      ->check(CLI::IsMember(association_kind_names()))
      ->capture_default_str();
  app.add_option("--calibration", options->calibration,
                 "calibration.json with the target camera (projective association of point cloud files)");
  app.add_option("--init", options->init,
                 "Initial T_target_source: JSON with T_target_source, a bare JSON 4x4 (row-major) or 16 numbers");
  app.add_flag("--global", options->global, "Start from a global registration (FPFH + RANSAC) instead of --init");
  app.add_option("--global-voxel", options->global_voxel,
                 "Global registration sampling scale [m], or 'auto': from the clouds' point spacing and size")
      ->capture_default_str();
  app.add_option("--max-correspondence-distance", options->max_distance_m, "Pairing gate [m]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--max-iterations", options->max_iterations, "Iteration budget")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--voxel", options->voxel_m, "Voxel-grid both clouds first [m] (0: no)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--kernel", options->kernel, "Robust kernel")
      ->check(CLI::IsMember(robust_kernel_names()))
      ->capture_default_str();
  app.add_option("--kernel-scale", options->kernel_scale, "Kernel scale [m], or 'adaptive' (3 x robust sigma)")
      ->capture_default_str();
  app.add_option("--rejector", options->rejectors,
                 "Repeatable: distance:M, median:FACTOR, one-to-one, normal-angle:DEG, trimmed:FRACTION");
  app.add_flag("--mutual", options->mutual, "kd-tree: keep reciprocal nearest neighbours only");
  app.add_option("--ndt-resolution", options->ndt_resolutions_m,
                 "NDT cell edge [m]; a comma-separated list runs coarse-to-fine levels in that order (0.1,0.05,0.02)")
      ->delimiter(',')
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--ndt-min-points", options->ndt_min_points, "NDT: fewest points a cell needs for a Gaussian")
      ->check(CLI::Range(3, 1000000))
      ->capture_default_str();
  app.add_option("--ndt-step", options->ndt_step_m, "NDT: longest line-search step (data displacement) [m]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--translation-epsilon", options->translation_epsilon_m, "Converged below this update [m]")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--rotation-epsilon", options->rotation_epsilon_deg, "... and below this rotation [deg]")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--step-epsilon-sigma", options->step_epsilon_sigma,
                 "... and below this many standard deviations of the pose in every direction (0: off)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--threads", options->threads, "OpenMP threads (results do not depend on it)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_flag("--trace", options->trace, "JSON: include every iteration");
  app.add_flag("--json", options->json, "Machine-readable output (one JSON object)");
  command.run = [options] { return run(*options); };
  return command;
}

}  // namespace recal::cli
