#pragma once
// A real frame re-seen from a moved camera: real geometry, a synthetic bump with exact ground truth.
//
// Frames and units:
//   reference  the camera that took the input frame (x right, y down, z forward, metres).
//   current    the same camera after the bump. T_reference_current is its pose in the reference camera's frame,
//              p_reference = T_reference_current * p_current: exactly what registering the re-seen frame (source)
//              onto the input frame (target) must find.
//   Depth images hold z along the optical axis in raw units of Calibration::depth_scale_m; p = z * ray(u, v), the
//   ray through the pixel with the lens distortion removed (core/ray_table.hpp). Both cameras have the
//   calibration's intrinsics: the current image is projected with the same Brown–Conrady model (rational terms
//   too), so its distortion is the real camera's.
//
// Method: every valid pixel is lifted to 3-D, moved into the current camera and projected. Neighbouring pixels of a
// 2x2 cell that lie on one surface form two triangles (the diagonal with the smaller depth step), which are
// rasterised into the current image with a z-buffer (nearest surface wins), depth interpolated as 1/z (exact for a
// plane under perspective). Triangles cover what the samples of a slanted surface would leave as pinholes; pixels
// that connect to no neighbour are splatted alone. Two neighbours count as one surface while their depth step is at
// most `edge_noise_sigmas` sigma of the difference of two noisy depths plus `edge_step_per_px` of the depth per
// pixel of distance: a larger step is an occlusion edge and stays open, so what the reference camera could not see
// (the shadow of an object, the surface revealed beside it) is invalid in the re-seen frame, never bridged.
// A target pixel takes IR and colour of the winning triangle's nearest vertex (no blending, values stay the
// sensor's). Then fresh axial noise from Calibration::depth_noise is added (the warped depths keep the input's own
// noise; the fresh draw makes the re-seen frame's noise independent of the input's, as a second capture's is) and
// the depth is quantised to raw units; depths that leave the calibration's range, or round to an invalid code, are
// invalid. Pixels that see nothing are invalid (0, or the calibration's first invalid code when 0 is a valid value)
// with IR 0 and black colour.
//
// What it cannot do: surfaces the reference camera did not see stay holes; IR keeps the reference's amplitude
// (no re-shading for the new range and incidence); mixed pixels of the input move with their depth.
//
// Determinism and threads: the z-buffer keeps the smallest (depth, source pixel) key per pixel, which does not
// depend on the order in which triangles arrive, and the noise of target pixel i comes from the counter-based stream
// (seed, frame_key, i) (sim/random.hpp); the output is the same bytes for any num_threads. A ReseenFrameWarper is
// immutable after construction; warp() is const and may run concurrently.

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "recal/core/calibration.hpp"
#include "recal/core/frame.hpp"
#include "recal/core/ray_table.hpp"

namespace recal::sim {

struct ReseenOptions {
  bool noise = true;            ///< add fresh axial noise (Calibration::depth_noise)
  double noise_scale = 1.0;     ///< multiplies the model's sigma
  std::uint64_t seed = 1;       ///< noise seed
  std::uint64_t frame_key = 0;  ///< frames with different keys get independent noise
  /// Depth-edge test between neighbours: allowed step = edge_noise_sigmas * sqrt(2) * sigma(z)
  /// + edge_step_per_px * z * (pixel distance). 0.02 keeps a surface up to ~82 degrees of incidence whole at
  /// f = 366 px (the step of a plane per pixel is z tan(theta) / f).
  double edge_noise_sigmas = 3.0;
  double edge_step_per_px = 0.02;
  /// Triangles whose projection has a side longer than this [px] are dropped: a surface that grows that much under
  /// a bump was seen at grazing incidence, and stretching its samples would invent depth.
  double max_triangle_side_px = 8.0;
  int num_threads = 1;  ///< OpenMP threads, 0 = all available; the result does not depend on it
};

class ReseenFrameWarper {
 public:
  /// Builds the ray table of the calibration's camera. Throws recal::Error naming the calibration field when
  /// Calibration::validate fails.
  explicit ReseenFrameWarper(const Calibration& calibration);

  /// The frame the camera at T_reference_current sees of `frame`'s surfaces (index and timestamp kept; IR and
  /// colour when the input has them). Throws recal::Error (kBadInput) when an image's size differs from the
  /// camera's, (kUsage) for a non-rigid motion or options that cannot work.
  Frame warp(const Frame& frame, const Eigen::Isometry3d& T_reference_current, const ReseenOptions& options = {}) const;

  const Calibration& calibration() const { return calibration_; }

 private:
  Calibration calibration_;
  RayTable rays_;
  std::vector<float> depth_m_;  ///< raw code -> z [m], NaN for invalid codes and depths outside the range
  double x_min_ = 0, x_max_ = 0, y_min_ = 0, y_max_ = 0;  ///< normalised image plane the lens model covers
  std::uint16_t invalid_ = 0;                             ///< the code written where nothing is seen
};

/// One-off convenience: ReseenFrameWarper(calibration).warp(frame, T_reference_current, options).
Frame reseen_frame(const Frame& frame, const Calibration& calibration, const Eigen::Isometry3d& T_reference_current,
                   const ReseenOptions& options = {});

}  // namespace recal::sim
