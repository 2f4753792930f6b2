#pragma once
// recal's registration API: register two clouds, with or without an initial guess. Needs only the registration
// component (Eigen and nanoflann): find_package(recal COMPONENTS registration), or pkg-config recal-registration.
//
//   register_clouds(source, target, RegistrationSettings, initial_T_target_source) -> RegistrationResult
//       the fine registration (ICP, NICP, GICP, NDT, symmetric point-to-plane) from a guess;
//       registration/registration.hpp (the settings), registration/registration_result.hpp (T_target_source,
//       status, fitness, covariance, unconstrained directions)
//   register_global(source, target, GlobalRegistrationOptions) -> GlobalRegistrationResult
//       a coarse pose without a guess (FPFH + RANSAC), to start register_clouds from;
//       registration/global_registration.hpp
//
// The other headers of recal/registration/ are pieces these use and a user may want on their own: the convergence
// criteria, robust kernels, the degeneracy report, RANSAC on 3D-3D matches (ransac.hpp), FPFH, Umeyama's closed form,
// and the per-patch information of a pose (patch_information.hpp).
//
// recal/registration/engine/ holds the engine's extension points, for writing a new method rather than using one:
// the loop (registration_loop.hpp: run_registration_loop on RegistrationPieces), the problem and cloud layout it
// reads (registration_problem.hpp, registration_cloud.hpp), and its pieces, each an interface with recal's own
// implementations: associators (associator.hpp, kd_tree_associator.hpp, projective_associator.hpp), rejectors
// (rejectors.hpp), residual models (residual_model.hpp, point_to_point.hpp, point_to_plane.hpp, plane_to_plane.hpp,
// symmetric_point_to_plane.hpp, ndt.hpp) and the line search (line_search.hpp). docs/REGISTRATION.md describes the
// loop and its pieces.
//
// Frames: T_target_source maps source coordinates into the target frame. Units: metres; degrees only in fields
// named _deg. Thread-safety: both calls are reentrant; results do not depend on num_threads (bitwise).

#include "recal/registration/global_registration.hpp"
#include "recal/registration/registration.hpp"
#include "recal/registration/registration_result.hpp"
