#pragma once
// The source study's registration parameters (chapter 4, see ../shared/STUDY_EXPERIMENTS.md), mapped onto recal's
// RegistrationSettings.
//
// The study ran PCL, whose default convergence test stops when one iteration's incremental transform has a squared
// translation below `transformation_epsilon` [m^2] AND a rotation whose cosine exceeds cos(rotation epsilon). recal's
// relative-transformation criterion is the same AND of two bounds, with the translation given as a length [m] (and
// measured at the data's centroid rather than at the frame origin), so
//   translation_epsilon_m = sqrt(transformation_epsilon),  rotation_epsilon_deg = the study's angle,
// plus the iteration budget. Every other criterion (absolute and relative MSE, divergence guard, similar
// iterations) stays off, as it was in the study. "No correspondence rejection" is an unlimited association distance
// (PCL's default) and no rejector.
//
// Thread-safety: pure functions.

#include "recal/registration/registration.hpp"

namespace recal::experiments {

/// Phase 1, the bunny (4.1.1): no filtering, no rejection; stop on a squared translation step of 1e-7 m^2
/// (3.16e-4 m), a rotation step of 0.5 deg or 1000 iterations (per level).
///
/// NDT was not run by the study (its cell size depends on the scene's scale, 4 intro); recal's choice for the
/// 15 cm bunny is coarse to fine over 20, 10 and 3 cm cells (Magnusson 2009, sec. 6.3), each cell scored on its own
/// (no neighbour search). Measured on the bunny against single grids of 2-8 cm with and without the neighbour
/// search: as accurate at the identity as a 3 cm grid (0.8 mm, 0.3 deg) and correct over the widest range (x
/// translations to 0.1 m instead of 0.06 m, 14 of 16 rotations of 0-45 deg about z instead of at most 10).
RegistrationSettings study_bunny_settings(RegistrationMethod method);

/// Phase 2, the empty work bench (4.2): correspondences farther than 0.5 m rejected; stop on 1e-7 m^2, 0.1 deg or
/// 100 iterations.
RegistrationSettings study_workcell_settings(RegistrationMethod method);

/// Phase 3, IR keypoints (4.3): correspondences farther than 0.5 m rejected; stop on 1e-8 m^2 (1e-4 m), 0.1 deg or
/// 100 iterations.
RegistrationSettings study_keypoint_settings(RegistrationMethod method);

}  // namespace recal::experiments
