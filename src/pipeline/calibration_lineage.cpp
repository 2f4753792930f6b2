#include "recal/pipeline/calibration_lineage.hpp"

#include <cstdio>
#include <filesystem>

#include "recal/core/error.hpp"
#include "recal/core/pose.hpp"

namespace recal {

namespace {

// Two capture poses are the same when they agree to a micrometre and a microradian: far below what a recalibration
// resolves, far above the rounding of a pose written to JSON and read back (which is exact) or typed to 9 digits.
constexpr double kSamePoseTranslationM = 1e-6;
constexpr double kSamePoseRotationRad = 1e-6;

constexpr const char* kRecapturedHint =
    "if the reference frames were captured at this file's T_world_camera, state it (recalibrate --reference-recaptured)";

bool same_pose(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return translation_distance_m(a, b) <= kSamePoseTranslationM && rotation_distance_rad(a, b) <= kSamePoseRotationRad;
}

std::string describe_difference(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  char text[96];
  std::snprintf(text, sizeof text, "%.3f mm and %.4f deg", 1e3 * translation_distance_m(a, b),
                rad_to_deg(rotation_distance_rad(a, b)));
  return text;
}

// The pose a calibration says its reference frames were captured at; throws naming the file when it cannot say.
Eigen::Isometry3d capture_pose(const CalibrationSource& source, const std::string& checksum,
                               const std::string& reference_name) {
  const Calibration& c = *source.calibration;
  if (c.reference) {
    if (c.reference->frame_checksum != checksum) {
      throw Error(source.file, "its reference anchor names other frames (" + c.reference->frame_checksum +
                                   ") than the first frame of " + reference_name + " (" + checksum +
                                   "): the reference was re-captured since this calibration was made; " +
                                   kRecapturedHint);
    }
    return c.reference->T_world_camera;
  }
  if (source.recommitted) {
    throw Error(source.file, "a recalibration replaced this file (see calibration_history/ beside it) without recording "
                             "the pose the reference was captured at, so its T_world_camera may already hold a "
                             "recalibrated pose; restore the calibration the reference was captured with (the "
                             "oldest history entry), or " + std::string(kRecapturedHint));
  }
  return c.T_world_camera;
}

}  // namespace

Calibration anchored_calibration(const CalibrationSource& recording, const std::optional<CalibrationSource>& given,
                                 const std::string& first_frame_checksum, ReferenceCapture capture) {
  const CalibrationSource& used = given ? *given : recording;
  Calibration anchored = *used.calibration;
  // The recording the frames belong to: the directory of its calibration.json (the name as given without one).
  const std::filesystem::path directory = std::filesystem::path(recording.file).parent_path();
  const std::string reference_name = directory.empty() ? recording.file : directory.string();
  if (capture == ReferenceCapture::kRecaptured) {
    anchored.reference = ReferenceAnchor{anchored.T_world_camera, first_frame_checksum};
    return anchored;
  }
  const Eigen::Isometry3d pose = capture_pose(used, first_frame_checksum, reference_name);
  if (given) {
    // The recording's own calibration must agree. When it cannot say (it is the stale one), the given calibration
    // speaks for the frames only if its anchor names them.
    std::optional<Eigen::Isometry3d> recorded;
    try {
      recorded = capture_pose(recording, first_frame_checksum, reference_name);
    } catch (const Error&) {
      if (!given->calibration->reference) throw;
    }
    if (recorded && !same_pose(pose, *recorded)) {
      throw Error(given->file, "the pose the reference was captured at is " + describe_difference(pose, *recorded) +
                                   " away from the one in " + recording.file +
                                   "; recal composes every recalibration from the reference's capture pose, so the "
                                   "two must agree: set the pose in " + recording.file + ", or " + kRecapturedHint);
    }
  }
  anchored.T_world_camera = pose;
  anchored.reference = ReferenceAnchor{pose, first_frame_checksum};
  return anchored;
}

Calibration updated_calibration(const Calibration& anchored, const Eigen::Isometry3d& T_world_camera,
                                RecalibrationRecord record) {
  if (!anchored.reference) {
    throw Error("updated_calibration: the calibration has no reference anchor (build it with anchored_calibration)",
                ErrorKind::kUsage);
  }
  Calibration updated = anchored;
  updated.T_world_camera = T_world_camera;
  // Re-orthonormalise: a pose composed in double stays rigid to ~1e-15, far inside the 1e-6 the file requires, and
  // it is composed from the fixed anchor every time, so no chain of recalibrations accumulates rounding either.
  updated.T_world_camera.linear() = nearest_rotation(T_world_camera.linear());
  record.T_reference_current = anchored.reference->T_world_camera.inverse() * updated.T_world_camera;
  record.T_reference_current.linear() = nearest_rotation(record.T_reference_current.linear());
  updated.recalibration = std::move(record);
  return updated;
}

}  // namespace recal
