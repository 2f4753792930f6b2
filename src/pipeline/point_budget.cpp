#include "recal/pipeline/point_budget.hpp"

#include "recal/core/error.hpp"
#include "recal/registration/registration.hpp"

namespace recal {

namespace {

template <class Pixel>
Image<Pixel> every_step(const Image<Pixel>& image, int step) {
  Image<Pixel> out((image.width + step - 1) / step, (image.height + step - 1) / step);
  for (int v = 0; v < out.height; ++v) {
    for (int u = 0; u < out.width; ++u) out.at(u, v) = image.at(step * u, step * v);
  }
  return out;
}

}  // namespace

int sampling_step(const Intrinsics& camera) {
  const std::size_t pixels = static_cast<std::size_t>(camera.width) * static_cast<std::size_t>(camera.height);
  int step = 1;
  while (pixels / (4 * static_cast<std::size_t>(step) * static_cast<std::size_t>(step)) >= kPixelBudget) step *= 2;
  return step;
}

Calibration sampled_calibration(const Calibration& calibration, int step) {
  if (step < 1) throw Error("sampled_calibration: step must be at least 1", ErrorKind::kUsage);
  Calibration out = calibration;
  out.camera = subsample_intrinsics(calibration.camera, step);
  return out;
}

Frame sampled_frame(const Frame& frame, int step) {
  if (step < 1) throw Error("sampled_frame: step must be at least 1", ErrorKind::kUsage);
  if (step == 1) return frame;
  Frame out;
  out.index = frame.index;
  out.timestamp_s = frame.timestamp_s;
  out.depth = every_step(frame.depth, step);
  if (frame.ir) out.ir = every_step(*frame.ir, step);
  if (frame.color) out.color = every_step(*frame.color, step);
  return out;
}

PatchOptions sampled_patches(PatchOptions patches, int step) {
  patches.patch_px *= step;
  return patches;
}

RegistrationSettings sampled_schedule(RegistrationSettings settings, int step) {
  int shift = 0;
  while ((2 << shift) <= step) ++shift;
  if (shift == 0) return settings;
  if (settings.schedule.empty()) settings.schedule.emplace_back(0);
  for (ScheduleLevel& level : settings.schedule) {
    level.source_pyramid_level = level.source_pyramid_level.value_or(level.pyramid_level);
    level.pyramid_level += shift;
  }
  return settings;
}

FrameSampling::FrameSampling(const Backprojector& full)
    : step_(sampling_step(full.calibration().camera)),
      width_(full.calibration().camera.width),
      height_(full.calibration().camera.height) {
  if (step_ > 1) own_ = std::make_shared<const Backprojector>(sampled_calibration(full.calibration(), step_));
  backprojector_ = own_ ? own_.get() : &full;
}

const Frame& FrameSampling::read(const Frame& frame, Frame& storage) const {
  if (!frame.depth.same_size(width_, height_)) {
    throw Error("frame " + std::to_string(frame.index) + ": the depth image is " + std::to_string(frame.depth.width) +
                "x" + std::to_string(frame.depth.height) + " but the calibration's camera is " +
                std::to_string(width_) + "x" + std::to_string(height_));
  }
  if (step_ == 1) return frame;
  storage = sampled_frame(frame, step_);
  return storage;
}

}  // namespace recal
