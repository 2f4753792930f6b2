#pragma once
// How many of a frame's pixels recal reads: a fixed budget of points, not the sensor's resolution.
//
// The pose needs a fixed number of well-spread points, and recal's stages and thresholds (the fine stage's
// pyramid, the verdict's comparison stride and its minimum point counts, the patches the pose's information is
// counted on, the monitor's sample grid) are set for the Kinect v2's 512x424 frame. A larger frame is read at every
// `step`-th pixel in rows and columns, step the largest power of two that still leaves at least kPixelBudget
// pixels: every stage then sees between one and four budgets of points spread uniformly over the same field of
// view, so each keeps information in every direction (a uniform grid thins every surface alike), and the cost of a
// recalibration is that of a frame of 1 to 4 budgets whatever the sensor.
//
//   frame        pixels   step   pixels read
//   512x424       217k      1      217k
//   640x576       369k      1      369k
//   1024x1024    1049k      2      262k
//   1280x720      922k      2      230k
//   1280x1152    1475k      2      369k
//   2048x1536    3146k      2      786k
//
// What follows from the step, everywhere in the pipeline: the current frame is backprojected at every step-th pixel
// (its own ray table, subsample_intrinsics); the fine stage's target pyramid starts step times coarser (its finest
// level is the reference read the same way); the verdict's and the mode choice's strides count pixels of the read
// frame, and its image tiles and the reference's patches are `step` times larger in reference pixels, so each
// holds as many points as at 512x424; the keypoints are found on the read IR image; the monitor samples every
// stride x step-th pixel.
//
// Thread-safety: pure functions.

#include <cstddef>
#include <memory>

#include "recal/core/calibration.hpp"
#include "recal/core/frame.hpp"
#include "recal/core/intrinsics.hpp"
#include "recal/geometry/backproject.hpp"
#include "recal/registration/patch_information.hpp"
#include "recal/registration/registration.hpp"

namespace recal {

/// Pixels of the frame recal's stages are set for (Kinect v2, 512x424).
constexpr std::size_t kPixelBudget = 512 * 424;

/// The largest power of two s with (width x height) / s^2 >= kPixelBudget (1 for frames up to 4 budgets).
int sampling_step(const Intrinsics& camera);

/// The calibration of the frame read at every `step`-th pixel (subsample_intrinsics; everything else unchanged).
/// `step` 1 gives the calibration as it is.
Calibration sampled_calibration(const Calibration& calibration, int step);

/// Depth, IR and colour at every `step`-th pixel in each direction (pixel (u, v) of the result is (step u, step v)
/// of the frame: no averaging, so depth is never mixed across an edge and keypoints lift onto a measured depth).
/// Index and timestamp kept.
Frame sampled_frame(const Frame& frame, int step);

/// The reference's patches `step` times larger in reference pixels: as many read pixels per patch as at the budget.
PatchOptions sampled_patches(PatchOptions patches, int step);

/// `settings` for a source read at every `step`-th pixel against a full-resolution organized target: each schedule
/// level's target pyramid level is raised by log2(step), its source level (in pixels of the read source) kept, so
/// every level pairs as many points with a target as fine as at the budget. `step` a power of two.
RegistrationSettings sampled_schedule(RegistrationSettings settings, int step);

/// How a camera's frames are read: the step, and the calibration and backprojector (its own ray table, built once)
/// of the read frame. Thread-safety: immutable after construction; read() and backprojector() may run concurrently.
class FrameSampling {
 public:
  /// `full` backprojects the camera's full frame (a reference model's): used as it is at step 1, so it must outlive
  /// the sampling; above 1 the sampling builds its own.
  explicit FrameSampling(const Backprojector& full);
  int step() const { return step_; }
  /// The calibration of the read frame (the camera's own when step is 1).
  const Calibration& calibration() const { return backprojector_->calibration(); }
  const Backprojector& backprojector() const { return *backprojector_; }
  /// The frame at every step-th pixel: `frame` itself at step 1, else `storage` filled with it. Throws recal::Error
  /// when its depth size differs from the camera's.
  const Frame& read(const Frame& frame, Frame& storage) const;

 private:
  int step_ = 1;
  int width_ = 0, height_ = 0;  ///< of the camera's full frame [px]
  std::shared_ptr<const Backprojector> own_;  ///< the read frame's, when step is above 1
  const Backprojector* backprojector_ = nullptr;
};

}  // namespace recal
