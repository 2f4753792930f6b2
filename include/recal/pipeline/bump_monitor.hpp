#pragma once
// The bump monitor: a cheap per-frame decision whether the camera or the bench moved relative to the reference.
//
// At construction it samples the reference on a grid (every `stride`-th pixel) where the reference has a point and
// a normal. Per frame it reads the current depth at the same pixels and
//   1. classifies, at the identity pose, each sample against the reference surface (depth_consistency.hpp):
//      consistent, a near miss (what a motion produces), or unrelated - in front (people, new objects: ignored) or
//      far behind (the scene itself moved a lot);
//   2. estimates the small motion that explains the differences with the registration loop itself
//      (point-to-plane, each sample paired with its own pixel, Tukey kernel with the sensor's noise scale), so a
//      person covering part of the view pulls nothing, and reads the motion's uncertainty from the loop's covariance.
// A frame is `moved` when the motion is both above the floor (min_translation_m / min_rotation_deg) and
// significant (z-score above `significance`), or when the motion is too large for the linear estimate and shows
// instead as disagreement spread over the image: most image tiles disagree in depth (near misses, far behind), or,
// with IR, most textured tiles no longer correlate with the reference's texture (a slide along the floor and bench
// top, whose depth stays as it was). A move is confirmed after `confirm_frames` moved frames in a row; after that, the scene is `settled` once `quiet_frames` consecutive frames agree with each other, and that frame
// is the one to recalibrate on.
//
// Frames: the motion is T_reference_current (current camera -> reference camera) [m, deg].
// Thread-safety: observe() and reset() change the monitor's state (the move history): one monitor per stream, used
// from one thread at a time (or under the caller's lock). Monitors and recalibrators may share one reference model.

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <vector>

#include "recal/core/frame.hpp"
#include "recal/pipeline/depth_consistency.hpp"
#include "recal/pipeline/reference_model.hpp"
#include "recal/registration/engine/registration_cloud.hpp"

namespace recal {

struct MonitorOptions {
  int stride = 6;                   ///< sample every stride-th pixel in each direction
  double min_translation_m = 0.001; ///< motions below both floors count as static [m]
  double min_rotation_deg = 0.05;   ///< [deg]
  double significance = 6.0;        ///< z-score of the motion estimate needed to call it real
  /// A motion too large for the linear estimate still shows as disagreement everywhere: the frame counts as moved
  /// when more than this fraction of the image tiles (tiles x tiles) disagree, a tile disagreeing when most of its
  /// visible samples are near misses or lie behind the reference. Counted per tile, not per sample, because a person
  /// who stood in the reference and walked away uncovers one region, however large, not the whole image.
  double max_disagreeing_tile_fraction = 0.5;
  double tile_disagreement = 0.5;  ///< fraction of a tile's visible samples that makes it a disagreeing tile
  int tiles = 8;
  /// A camera sliding along the scene's dominant planes (floor, bench top, wall) leaves their depth as it was; the
  /// IR texture moves with it. With IR in both frames, a tile whose reference texture has at least
  /// `min_ir_contrast` (standard deviation of log IR) and whose IR correlates with the reference's below
  /// `min_ir_correlation` has changed; the frame counts as moved when more than max_changed_texture_fraction of the
  /// textured tiles changed (people change the tiles they cover, a slide all of them). Gain changes do not count:
  /// the correlation is normalised.
  double min_ir_contrast = 0.1;
  double min_ir_correlation = 0.8;
  double max_changed_texture_fraction = 0.5;
  /// Fraction of samples that must be visible (valid in both, not hidden by something in front) for a decision;
  /// fewer: `occluded`, which is never a move.
  double min_visible_fraction = 0.2;
  int confirm_frames = 2;           ///< moved frames in a row that confirm a move
  int quiet_frames = 2;             ///< frames in a row that agree with each other after a move: settled
  /// Fraction of the samples whose depth is unchanged frame to frame (within 2 tau), among those that changed by
  /// less than the gross gate (larger jumps are people moving).
  double quiet_agreement = 0.9;
  ConsistencyOptions consistency;   ///< tau of the comparisons
};

enum class MonitorState {
  kStatic,    ///< the scene agrees with the reference
  kSuspect,   ///< this frame moved, not confirmed yet
  kMoved,     ///< a move is confirmed and the scene is still moving (or not yet quiet)
  kSettled,   ///< after a confirmed move, the scene has been quiet for quiet_frames: recalibrate now
  kOccluded,  ///< too little of the reference is visible to decide
};
std::string to_string(MonitorState state);

struct MonitorObservation {
  int frame_index = 0;
  bool moved = false;                ///< this frame differs from the reference by a real motion
  MonitorState state = MonitorState::kStatic;
  bool event = false;                ///< the move was confirmed at this frame
  double translation_m = 0;          ///< estimated motion, T_reference_current [m]
  double rotation_deg = 0;           ///< [deg]
  double z_score = 0;                ///< size of the motion in standard deviations of its estimate
  std::size_t samples = 0;           ///< reference samples
  ConsistencyCounts counts;          ///< at the identity pose
  std::size_t judged_tiles = 0;      ///< image tiles with enough visible samples to judge
  std::size_t disagreeing_tiles = 0; ///< of those, the tiles whose samples mostly disagree with the reference
  std::size_t textured_tiles = 0;    ///< tiles with IR texture in the reference (0 without IR)
  std::size_t changed_texture_tiles = 0;  ///< of those, the tiles whose IR no longer correlates
  double time_ms = 0;
};

/// The monitor's move history, one visible frame at a time (MonitorState without kOccluded): a move is confirmed
/// after `confirm_frames` moved frames in a row; after a confirmed move, the scene is settled once `quiet_frames`
/// frames in a row were quiet, or static again at a quiet frame without motion (the camera was put back where the
/// reference was). Occluded frames are not given to it: they leave the history as it is.
/// Thread-safety: next() and reset() change the history; one per stream.
class MoveHistory {
 public:
  /// Reads confirm_frames and quiet_frames (a count below 1 counts as 1).
  explicit MoveHistory(const MonitorOptions& options = {});

  struct Step {
    MonitorState state = MonitorState::kStatic;
    bool event = false;  ///< the move was confirmed at this frame
  };
  /// The next frame: whether it moved against the reference, and whether its depth agreed with the frame before.
  Step next(bool moved, bool quiet);
  void reset();

 private:
  int confirm_frames_;
  int quiet_frames_;
  int moved_run_ = 0;
  int quiet_run_ = 0;
  bool confirmed_ = false;
};

class BumpMonitor {
 public:
  /// Shares ownership of `reference`. Throws recal::Error (kUsage) for a null model or out-of-range options.
  explicit BumpMonitor(std::shared_ptr<const ReferenceModel> reference, MonitorOptions options = {});
  /// The same with a model of its own, moved in or copied (safe with a temporary).
  explicit BumpMonitor(ReferenceModel reference, MonitorOptions options = {});

  /// Decides for one frame; frames are expected in time order. Throws recal::Error when the frame's size differs
  /// from the calibration.
  MonitorObservation observe(const Frame& frame);
  /// Forgets the move history (after a recalibration, with a new monitor on the new reference, or to re-arm).
  void reset();

  std::size_t samples() const { return pixels_.size(); }
  const ReferenceModel& reference() const { return *reference_; }

 private:
  std::shared_ptr<const ReferenceModel> reference_;  ///< never null
  MonitorOptions options_;
  std::vector<std::uint32_t> pixels_;  ///< sampled pixel indices
  std::vector<std::uint16_t> tile_of_; ///< per sample: its image tile (row-major, options_.tiles per side)
  // The stages of observe(), in order (bump_monitor.cpp).
  struct SampleComparison;
  /// The current depth at the samples against the reference at the identity pose (fills `counts`), and against the
  /// previous frame (and remembers this frame's depth for the next).
  SampleComparison compare_samples(const Frame& frame, ConsistencyCounts& counts);
  /// Whether most judged image tiles disagree in depth; fills the observation's tile counts.
  bool disagreement_everywhere(const SampleComparison& comparison, MonitorObservation& observation) const;
  /// Whether the IR texture moved (see MonitorOptions::min_ir_contrast); fills the observation's texture counts.
  bool texture_changed(const Frame& frame, std::size_t tile_count, MonitorObservation& observation) const;
  /// Whether the motion fitted to the samples is above the floors and significant; fills the observation's motion.
  bool significant_motion(const PointCloud& source, MonitorObservation& observation) const;

  std::vector<float> reference_log_ir_; ///< per sample: log(1 + IR) of the reference; empty without IR
  PointCloud target_;                  ///< the reference at the samples, with normals (unorganized)
  std::shared_ptr<const RegistrationCloud> loop_target_;  ///< target_ laid out for the motion fit, once
  std::vector<float> previous_depth_m_;  ///< last frame's depth at the samples (NaN: none), for quietness
  MoveHistory history_;
};

}  // namespace recal
