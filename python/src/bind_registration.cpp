// recal.register and recal.RegistrationResult: the registration engine (registration/registration.hpp) on numpy
// point arrays.
#include <pybind11/stl.h>

#include <cstdio>

#include "arrays.hpp"
#include "bindings.hpp"
#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"
#include "recal/registration/registration.hpp"

namespace recal::python {
namespace {

using namespace pybind11::literals;

// NDT cell edges: one number, or several for coarse-to-fine levels in the order given.
std::vector<double> cell_edges(const py::object& value) {
  std::vector<double> edges;
  if (py::isinstance<py::float_>(value) || py::isinstance<py::int_>(value)) {
    edges.push_back(value.cast<double>());
  } else {
    edges = value.cast<std::vector<double>>();
  }
  if (edges.empty()) throw Error("ndt_resolution must be a number or a list of numbers [m]", ErrorKind::kUsage);
  return edges;
}

RegistrationResult register_arrays(const py::object& source, const py::object& target, const std::string& method,
                                   const py::object& init, double max_correspondence_distance,
                                   const py::object& source_normals, const py::object& target_normals,
                                   int max_iterations, const py::object& kernel, const py::object& kernel_scale,
                                   double voxel_size, bool mutual, const py::object& ndt_resolution,
                                   double translation_epsilon, double rotation_epsilon_deg, bool estimate_normals,
                                   int normal_neighbors, double degeneracy_threshold, int num_threads) {
  PointCloud source_cloud, target_cloud;
  source_cloud.points = points_from(source, "source");
  source_cloud.width = source_cloud.points.size();
  target_cloud.points = points_from(target, "target");
  target_cloud.width = target_cloud.points.size();
  if (!source_normals.is_none()) source_cloud.normals = normals_from(source_normals, "source_normals", source_cloud.size());
  if (!target_normals.is_none()) target_cloud.normals = normals_from(target_normals, "target_normals", target_cloud.size());
  const Eigen::Isometry3d initial = init.is_none() ? Eigen::Isometry3d::Identity() : pose_from(init, "init");

  RegistrationSettings s;
  s.method = parse_registration_method(method);
  s.max_correspondence_distance_m = max_correspondence_distance;
  s.mutual = mutual;
  s.criteria.max_iterations = max_iterations;
  s.criteria.translation_epsilon_m = translation_epsilon;
  s.criteria.rotation_epsilon_deg = rotation_epsilon_deg;
  const std::vector<double> edges = cell_edges(ndt_resolution);
  s.ndt.resolution_m = edges.back();
  const bool ndt_levels = s.method == RegistrationMethod::kNdt && edges.size() > 1;
  if (voxel_size > 0 || ndt_levels) {
    for (std::size_t k = 0; k < (ndt_levels ? edges.size() : 1); ++k) {
      ScheduleLevel level;
      level.voxel_m = voxel_size;
      if (ndt_levels) level.ndt_resolution_m = edges[k];
      s.schedule.push_back(level);
    }
  } else if (voxel_size < 0) {
    throw Error("voxel_size must be >= 0 [m] (0: no voxel grid)", ErrorKind::kUsage);
  }
  s.kernel = kernel.is_none() ? "" : kernel.cast<std::string>();
  if (kernel_scale.is_none()) {
    s.kernel_scale.adaptive = true;
  } else {
    s.kernel_scale.value = kernel_scale.cast<double>();
  }
  s.estimate_missing_normals = estimate_normals;
  s.normals.k = normal_neighbors;
  s.normals.num_threads = num_threads;
  s.degeneracy_threshold = degeneracy_threshold;
  s.num_threads = num_threads;
  s.validate();

  py::gil_scoped_release unlocked;
  return register_clouds(source_cloud, target_cloud, s, initial);
}

std::string describe(const RegistrationResult& r) {
  char text[256];
  std::snprintf(text, sizeof text,
                "recal.RegistrationResult(%s after %d iterations, fitness %.3f, inlier_rmse %.3g m, %.1f deg, "
                "%.4f m, %d unconstrained directions, %.1f ms)",
                to_string(r.status).c_str(), r.iterations, r.fitness, r.inlier_rmse_m,
                rad_to_deg(rotation_angle_rad(r.T_target_source)), r.T_target_source.translation().norm(),
                r.degeneracy.degenerate_dofs, r.time_ms);
  return text;
}

}  // namespace

void bind_registration(py::module_& m) {
  py::class_<DegenerateDirection>(m, "DegenerateDirection",
                                  "A motion the data does not pin down (Gelfand et al. 2003): an eigenvector of the "
                                  "scale-normalised information matrix whose eigenvalue is small.")
      .def_readonly("relative_eigenvalue", &DegenerateDirection::relative_eigenvalue, "lambda / lambda_max")
      .def_property_readonly("rotation_axis", [](const DegenerateDirection& d) { return to_numpy(d.rotation_axis); },
                             "unit axis, or zeros for a translation (target frame)")
      .def_property_readonly("translation", [](const DegenerateDirection& d) { return to_numpy(d.translation); },
                             "unit direction, or zeros for a rotation (target frame)")
      .def_readonly("rotation_share", &DegenerateDirection::rotation_share, "in [0, 1]: how much of it is rotation")
      .def_readonly("description", &DegenerateDirection::description)
      .def("__repr__", [](const DegenerateDirection& d) { return "recal.DegenerateDirection(" + d.description + ")"; });

  py::class_<RegistrationResult>(m, "RegistrationResult",
                                 "What a registration returns; a failure the data causes is its status, never an "
                                 "exception. The covariance and Hessian are for the perturbation T <- exp(xi) T with "
                                 "xi = [rx, ry, rz, tx, ty, tz] ([rad], [m]) about the target frame's origin.")
      .def_property_readonly("T_target_source", [](const RegistrationResult& r) { return to_numpy(r.T_target_source); },
                             "4x4: maps source coordinates into the target frame")
      .def_property_readonly("status", [](const RegistrationResult& r) { return to_string(r.status); },
                             "converged, max_iterations, diverged, too_few_correspondences, degenerate, "
                             "not_converged")
      .def_property_readonly("converged", &RegistrationResult::ok, "status == 'converged'")
      .def_property_readonly("criterion", [](const RegistrationResult& r) { return to_string(r.criterion); },
                             "the stop criterion that ended the last level")
      .def_readonly("iterations", &RegistrationResult::iterations, "summed over levels")
      .def_readonly("num_source_points", &RegistrationResult::num_source_points, "usable source points")
      .def_readonly("num_correspondences", &RegistrationResult::num_correspondences,
                    "pairs at the final pose (after the distance gate)")
      .def_readonly("num_inliers", &RegistrationResult::num_inliers, "pairs that survived the rejectors")
      .def_readonly("fitness", &RegistrationResult::fitness, "num_inliers / num_source_points")
      .def_readonly("inlier_rmse", &RegistrationResult::inlier_rmse_m, "RMS distance of the inlier pairs [m]")
      .def_readonly("mse", &RegistrationResult::mse_m2, "the study's eq. (32) at the final pose [m^2]")
      .def_property_readonly("covariance", [](const RegistrationResult& r) { return to_numpy(Eigen::MatrixXd(r.covariance)); },
                             "6x6 covariance of xi [rad^2, rad m; m rad, m^2]")
      .def_property_readonly("hessian", [](const RegistrationResult& r) { return to_numpy(Eigen::MatrixXd(r.hessian)); },
                             "6x6 information matrix H of the method at the final pose")
      .def_property_readonly("gradient", [](const RegistrationResult& r) { return to_numpy(Eigen::MatrixXd(r.gradient)).reshape({6}); },
                             "the method's b at the final pose (6,)")
      .def_readonly("final_cost", &RegistrationResult::final_cost)
      .def_readonly("residual_variance", &RegistrationResult::residual_variance, "sigma^2 = 2 cost / (residuals - 6)")
      .def_property_readonly("degenerate_directions",
                             [](const RegistrationResult& r) { return r.degeneracy.directions; },
                             "the motions the data leaves unconstrained (translations first)")
      .def_property_readonly("degenerate_dofs", [](const RegistrationResult& r) { return r.degeneracy.degenerate_dofs; })
      .def_property_readonly(
          "relative_eigenvalues",
          [](const RegistrationResult& r) {
            return to_numpy(Eigen::MatrixXd(r.degeneracy.relative_eigenvalues)).reshape({6});
          },
          "ascending eigenvalues of the scale-normalised H over the largest (6,)")
      .def_property_readonly("condition_number", [](const RegistrationResult& r) { return r.degeneracy.condition_number; })
      .def_readonly("time_ms", &RegistrationResult::time_ms, "wall time of the registration [ms]")
      .def("__repr__", &describe);

  m.def("register", &register_arrays, "source"_a, "target"_a, "method"_a = to_string(RegistrationSettings{}.method),
        "init"_a = py::none(), "max_correspondence_distance"_a = RegistrationSettings{}.max_correspondence_distance_m,
        py::kw_only(), "source_normals"_a = py::none(),
        "target_normals"_a = py::none(), "max_iterations"_a = ConvergenceCriteria{}.max_iterations,
        "kernel"_a = py::none(),
        "kernel_scale"_a = py::none(), "voxel_size"_a = 0.0, "mutual"_a = RegistrationSettings{}.mutual,
        "ndt_resolution"_a = NdtOptions{}.resolution_m,
        "translation_epsilon"_a = ConvergenceCriteria{}.translation_epsilon_m.value_or(0),
        "rotation_epsilon_deg"_a = ConvergenceCriteria{}.rotation_epsilon_deg.value_or(0), "estimate_normals"_a = true,
        "normal_neighbors"_a = NormalOptions{}.k,
        "degeneracy_threshold"_a = RegistrationSettings{}.degeneracy_threshold,
        "num_threads"_a = RegistrationSettings{}.num_threads,
        R"(Registers `source` onto `target`: finds T_target_source with target ~ T_target_source @ source.

source, target: (N, 3) float32 or float64 arrays of finite points [m].
method: 'icp' (point-to-point), 'nicp' (point-to-plane, needs target normals), 'gicp' (plane-to-plane),
  'ndt' (point-to-distribution), 'symmetric' (symmetric point-to-plane).
init: the initial 4x4 T_target_source (None: the identity).
max_correspondence_distance: pairs farther apart are not associated [m].
source_normals, target_normals: (N, 3) unit normals; estimated (normal_neighbors nearest points, pointing
  towards the cloud's origin) where the method needs them and estimate_normals is True.
max_iterations: per level. kernel: None, 'huber', 'cauchy', 'tukey', 'geman_mcclure'; kernel_scale [m]
  (None: adaptive, 3 robust sigmas). voxel_size: voxel-grid both clouds first [m] (0: no).
mutual: keep reciprocal nearest neighbours only. ndt_resolution: NDT cell edge [m], or a list of edges run
  coarse to fine. translation_epsilon [m], rotation_epsilon_deg: converged once an update moves less.
degeneracy_threshold: relative eigenvalue below which a direction is unconstrained.
num_threads: results do not depend on it (bitwise).

Returns a RegistrationResult; a run the data makes fail is its status, never an exception. Raises
recal.BadInputError for arrays of the wrong shape or dtype or with NaN, recal.UsageError for settings that
cannot work. The GIL is released while it runs.)");
}

}  // namespace recal::python
