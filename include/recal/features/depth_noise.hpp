#pragma once
// Axial depth noise of a Kinect v2 class time-of-flight camera, for thresholds that follow the sensor:
// sigma_z(z) = 1.5 - 0.5 z + 0.3 z^2 [mm], z in metres (Fankhauser et al. 2015, "Kinect v2 for mobile robot
// navigation: evaluation and modeling", the axial model at normal incidence): 1.3 mm at 1 m, 2.7 mm at 2 m.

namespace recal {

/// sigma_z [m] at depth z_m [m].
inline double kinect_axial_sigma_m(double z_m) { return (1.5 - 0.5 * z_m + 0.3 * z_m * z_m) * 1e-3; }

}  // namespace recal
