#include "recal/pipeline/bump_monitor.hpp"

#include <chrono>
#include <cmath>

#include "recal/core/error.hpp"
#include "recal/pipeline/point_budget.hpp"
#include "recal/registration/engine/associator.hpp"
#include "recal/registration/engine/point_to_plane.hpp"
#include "recal/registration/engine/registration_loop.hpp"
#include "recal/registration/engine/registration_problem.hpp"

namespace recal {

namespace {

// Pairs each current sample with the reference sample of the same pixel: at the small motions the monitor looks
// for, a pixel sees the same surface point to within a fraction of a pixel.
class SamePixelAssociator final : public Associator {
 public:
  SamePixelAssociator(const RegistrationProblem& problem, double max_distance_m)
      : problem_(problem), max_distance_sq_(static_cast<float>(max_distance_m * max_distance_m)) {}

  std::string name() const override { return "same-pixel"; }

  void associate(const Eigen::Isometry3d& T_centred, int, Correspondences& out) const override {
    const RegistrationCloud& source = problem_.source();
    const RegistrationCloud& target = problem_.target();
    out.resize(source.size());
    // Single precision on the centred coordinates (metres from the centroids: micrometre resolution), so that the
    // loop streams through the coordinate arrays.
    const Eigen::Matrix3f R = T_centred.linear().cast<float>();
    const Eigen::Vector3f t = T_centred.translation().cast<float>();
    for (std::size_t e = 0; e < source.size(); ++e) {
      // Both clouds were built from the same sample list and the target keeps every sample, so the sample index
      // of a source element is its target element.
      const std::uint32_t j = source.source_index[e];
      const float sx = source.x[e], sy = source.y[e], sz = source.z[e];
      const float dx = R(0, 0) * sx + R(0, 1) * sy + R(0, 2) * sz + t.x() - target.x[j];
      const float dy = R(1, 0) * sx + R(1, 1) * sy + R(1, 2) * sz + t.y() - target.y[j];
      const float dz = R(2, 0) * sx + R(2, 1) * sy + R(2, 2) * sz + t.z() - target.z[j];
      const float d2 = dx * dx + dy * dy + dz * dz;
      out.target[e] = d2 <= max_distance_sq_ ? j : kNoMatch;
      out.distance_sq[e] = d2;
    }
  }

 private:
  const RegistrationProblem& problem_;
  float max_distance_sq_;
};

// Size of a motion in standard deviations of its estimate along its own direction.
double z_score(const Eigen::Vector3d& motion, const Eigen::Matrix3d& covariance) {
  const double size = motion.norm();
  if (!(size > 0)) return 0;
  const Eigen::Vector3d direction = motion / size;
  const double variance = direction.dot(covariance * direction);
  return variance > 0 ? size / std::sqrt(variance) : std::numeric_limits<double>::infinity();
}

}  // namespace

std::string to_string(MonitorState state) {
  switch (state) {
    case MonitorState::kStatic: return "static";
    case MonitorState::kSuspect: return "suspect";
    case MonitorState::kMoved: return "moved";
    case MonitorState::kSettled: return "settled";
    case MonitorState::kOccluded: return "occluded";
  }
  return "?";
}

BumpMonitor::BumpMonitor(std::shared_ptr<const ReferenceModel> reference, MonitorOptions options)
    : reference_(std::move(reference)), options_(options) {
  if (!reference_) throw Error("monitor: the reference model is null", ErrorKind::kUsage);
  const ReferenceModel& model = *reference_;
  options_.consistency.noise = model.calibration().depth_noise;
  if (options_.stride < 1 || options_.confirm_frames < 1 || options_.quiet_frames < 1 || options_.tiles < 1 ||
      options_.tiles > 64) {
    throw Error("monitor: stride, confirm_frames and quiet_frames must be at least 1, tiles in [1, 64]",
                ErrorKind::kUsage);
  }
  history_ = MoveHistory(options_);
  const PointCloud& cloud = model.cloud();
  // The stride counts pixels of the frame read at the point budget (point_budget.hpp): as many samples at any size.
  const std::size_t stride = static_cast<std::size_t>(options_.stride * sampling_step(model.calibration().camera));
  for (std::size_t v = stride / 2; v < cloud.height; v += stride) {
    for (std::size_t u = stride / 2; u < cloud.width; u += stride) {
      const std::size_t i = v * cloud.width + u;
      if (!cloud.valid[i] || !cloud.normals[i].allFinite()) continue;
      pixels_.push_back(static_cast<std::uint32_t>(i));
      const std::size_t tiles = static_cast<std::size_t>(options_.tiles);
      tile_of_.push_back(static_cast<std::uint16_t>((v * tiles / cloud.height) * tiles + u * tiles / cloud.width));
    }
  }
  target_.points.reserve(pixels_.size());
  target_.normals.reserve(pixels_.size());
  for (std::uint32_t i : pixels_) {
    target_.points.push_back(cloud.points[i]);
    target_.normals.push_back(cloud.normals[i]);
  }
  if (cloud.has_intensities()) {
    for (std::uint32_t i : pixels_) reference_log_ir_.push_back(std::log1p(std::max(0.0f, cloud.intensities[i])));
  }
  target_.width = target_.points.size();
  target_.height = 1;
  loop_target_ = RegistrationProblem::make_target(target_, PointToPlaneModel().attributes());
  previous_depth_m_.assign(pixels_.size(), std::numeric_limits<float>::quiet_NaN());
}

BumpMonitor::BumpMonitor(ReferenceModel reference, MonitorOptions options)
    : BumpMonitor(std::make_shared<const ReferenceModel>(std::move(reference)), options) {}

void BumpMonitor::reset() {
  history_.reset();
  std::fill(previous_depth_m_.begin(), previous_depth_m_.end(), std::numeric_limits<float>::quiet_NaN());
}

bool BumpMonitor::texture_changed(const Frame& frame, std::size_t tile_count, MonitorObservation& observation) const {
  if (reference_log_ir_.empty() || !frame.ir || frame.ir->pixels.size() != frame.depth.pixels.size()) return false;
  // Per tile: sums for the normalised cross-correlation of reference and current log IR over the samples that
  // have a return in both.
  struct Sums {
    double n = 0, a = 0, b = 0, aa = 0, bb = 0, ab = 0;
  };
  std::vector<Sums> tiles(tile_count);
  for (std::size_t k = 0; k < pixels_.size(); ++k) {
    const std::uint16_t raw = frame.ir->pixels[pixels_[k]];
    if (raw == 0) continue;
    const double a = reference_log_ir_[k], b = std::log1p(static_cast<double>(raw));
    Sums& t = tiles[tile_of_[k]];
    t.n += 1;
    t.a += a;
    t.b += b;
    t.aa += a * a;
    t.bb += b * b;
    t.ab += a * b;
  }
  for (const Sums& t : tiles) {
    if (t.n < 10) continue;
    const double va = t.aa / t.n - (t.a / t.n) * (t.a / t.n);
    const double vb = t.bb / t.n - (t.b / t.n) * (t.b / t.n);
    if (!(va > options_.min_ir_contrast * options_.min_ir_contrast)) continue;
    ++observation.textured_tiles;
    const double covariance = t.ab / t.n - (t.a / t.n) * (t.b / t.n);
    const double correlation = vb > 0 ? covariance / std::sqrt(va * vb) : 0.0;
    observation.changed_texture_tiles += correlation < options_.min_ir_correlation;
  }
  return observation.textured_tiles >= 8 &&
         static_cast<double>(observation.changed_texture_tiles) >
             options_.max_changed_texture_fraction * static_cast<double>(observation.textured_tiles);
}

// The per-sample outcome of one frame, for the decisions that follow.
struct BumpMonitor::SampleComparison {
  PointCloud source;  ///< the current points at the samples (NaN where the depth is invalid), unorganized
  std::vector<std::uint32_t> tile_visible;      ///< per image tile: samples visible against the reference
  std::vector<std::uint32_t> tile_disagreeing;  ///< of those, near misses and samples behind the reference
  std::size_t far_behind = 0;      ///< unrelated samples behind the reference (the scene itself moved)
  std::size_t quiet_compared = 0;  ///< samples compared with the previous frame (jumps beyond the gross gate left out)
  std::size_t quiet_agreeing = 0;  ///< of those, unchanged within 2 tau
};

namespace {

// Frame to frame: a still scene changes only where people move, by far more than the gross gate; a camera still
// swinging changes everywhere by a little. So jumps beyond the gate are left out.
void compare_with_previous(float z, float previous, float gross_m, float tau_m, std::size_t& compared,
                           std::size_t& agreeing) {
  if (previous != previous) return;  // no depth there in the previous frame
  const float change = std::abs(z - previous);
  if (change <= gross_m) {
    ++compared;
    agreeing += change <= 2 * tau_m;
  }
}

}  // namespace

BumpMonitor::SampleComparison BumpMonitor::compare_samples(const Frame& frame, ConsistencyCounts& counts) {
  const Calibration& calibration = reference_->calibration();
  const RayTable& rays = reference_->backprojector().rays();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::size_t tile_count = static_cast<std::size_t>(options_.tiles * options_.tiles);
  SampleComparison comparison;
  PointCloud& source = comparison.source;
  source.points.resize(pixels_.size());
  comparison.tile_visible.assign(tile_count, 0);
  comparison.tile_disagreeing.assign(tile_count, 0);
  const DepthClassifier classifier(options_.consistency, calibration.camera.fx);  // the calibration's noise model
  for (std::size_t k = 0; k < pixels_.size(); ++k) {
    const std::uint32_t i = pixels_[k];
    const std::uint16_t raw = frame.depth.pixels[i];
    if (!calibration.is_valid_depth(raw)) {
      source.points[k].setConstant(nan);
      previous_depth_m_[k] = nan;
      continue;
    }
    const float z = static_cast<float>(raw * calibration.depth_scale_m);
    const Eigen::Vector3f p(rays.x()[i] * z, rays.y()[i] * z, z);
    source.points[k] = p;
    const Eigen::Vector3f& q = target_.points[k];
    float r = 0;
    ++counts.compared;
    const std::uint16_t tile = tile_of_[k];
    switch (classifier.classify(p, q, target_.normals[k], r)) {
      case DepthRelation::kConsistent:
        ++counts.consistent;
        counts.sum_sq_residual_m2 += static_cast<double>(r) * r;
        ++comparison.tile_visible[tile];
        break;
      case DepthRelation::kNearMiss:
        ++counts.near_miss;
        ++comparison.tile_visible[tile];
        ++comparison.tile_disagreeing[tile];
        break;
      case DepthRelation::kUnrelated:
        ++counts.unrelated;
        // People are only ever in front; the scene behind the reference means it moved (or uncovered what a
        // person hid in the reference).
        if (z > q.z()) {
          ++comparison.far_behind;
          ++comparison.tile_visible[tile];
          ++comparison.tile_disagreeing[tile];
        }
        break;
    }
    compare_with_previous(z, previous_depth_m_[k], classifier.gross_m(q.z()), classifier.tau_m(q.z()),
                          comparison.quiet_compared, comparison.quiet_agreeing);
    previous_depth_m_[k] = z;
  }
  source.width = source.points.size();
  source.height = 1;
  counts.outside = pixels_.size() - counts.compared;
  return comparison;
}

bool BumpMonitor::disagreement_everywhere(const SampleComparison& comparison, MonitorObservation& observation) const {
  std::size_t judged_tiles = 0, disagreeing_tiles = 0;
  for (std::size_t t = 0; t < comparison.tile_visible.size(); ++t) {
    if (comparison.tile_visible[t] < 10) continue;  // too little of the tile visible to judge it
    ++judged_tiles;
    disagreeing_tiles += comparison.tile_disagreeing[t] > options_.tile_disagreement * comparison.tile_visible[t];
  }
  observation.judged_tiles = judged_tiles;
  observation.disagreeing_tiles = disagreeing_tiles;
  return static_cast<double>(disagreeing_tiles) >
         options_.max_disagreeing_tile_fraction * static_cast<double>(std::max<std::size_t>(judged_tiles, 1));
}

bool BumpMonitor::significant_motion(const PointCloud& source, MonitorObservation& observation) const {
  // The motion that explains the differences: a few Gauss-Newton steps of the registration loop with same-pixel
  // pairs; the Tukey scale is a few sensor sigmas, so occluders have no weight at all.
  const PointToPlaneModel model;
  const RegistrationProblem problem(source, loop_target_, model.attributes());
  const double noise = reference_->difference_noise_m();
  const SamePixelAssociator associator(problem, 0.05);
  const TukeyKernel kernel;
  RegistrationPieces pieces;
  pieces.associator = &associator;
  pieces.model = &model;
  pieces.kernel = &kernel;
  pieces.kernel_scale.value = std::max(0.005, 5 * noise);
  LoopSettings loop;
  loop.criteria.max_iterations = 3;
  loop.min_correspondences = 50;
  const RegistrationResult fit = run_registration_loop(problem, pieces, Eigen::Isometry3d::Identity(), loop);
  const Eigen::Isometry3d& T = fit.T_target_source;
  observation.translation_m = T.translation().norm();
  observation.rotation_deg = rad_to_deg(rotation_angle_rad(T));
  const Vector6d xi = se3_log(T);
  const double z_rotation = z_score(xi.head<3>(), fit.covariance.topLeftCorner<3, 3>());
  const double z_translation = z_score(T.translation(), fit.covariance.bottomRightCorner<3, 3>());
  observation.z_score = std::max(z_rotation, z_translation);
  const bool significant_translation =
      observation.translation_m > options_.min_translation_m && z_translation > options_.significance;
  const bool significant_rotation =
      observation.rotation_deg > options_.min_rotation_deg && z_rotation > options_.significance;
  return significant_translation || significant_rotation;
}

// Stages: compare the samples (against the reference and the previous frame); unless too little is visible, judge
// the tiles' depth, the IR texture and the fitted motion; then advance the move history.
MonitorObservation BumpMonitor::observe(const Frame& frame) {
  const auto start = std::chrono::steady_clock::now();
  const Calibration& calibration = reference_->calibration();
  if (!frame.depth.same_size(calibration.camera.width, calibration.camera.height)) {
    throw Error("monitor: frame " + std::to_string(frame.index) + " is " + std::to_string(frame.depth.width) + "x" +
                std::to_string(frame.depth.height) + ", the reference is " +
                std::to_string(calibration.camera.width) + "x" + std::to_string(calibration.camera.height));
  }
  MonitorObservation observation;
  observation.frame_index = frame.index;
  observation.samples = pixels_.size();

  const SampleComparison comparison = compare_samples(frame, observation.counts);
  const ConsistencyCounts& counts = observation.counts;
  const std::size_t visible = counts.consistent + counts.near_miss + comparison.far_behind;
  const bool occluded = pixels_.empty() || static_cast<double>(visible) <
                                               options_.min_visible_fraction * static_cast<double>(pixels_.size());
  if (occluded) {
    observation.state = MonitorState::kOccluded;
  } else {
    const bool texture_moved = texture_changed(frame, comparison.tile_visible.size(), observation);
    const bool disagreement = disagreement_everywhere(comparison, observation);
    const bool motion = significant_motion(comparison.source, observation);
    observation.moved = disagreement || texture_moved || motion;
    const bool quiet = comparison.quiet_compared > 0 &&
                       static_cast<double>(comparison.quiet_agreeing) >=
                           options_.quiet_agreement * static_cast<double>(comparison.quiet_compared);
    const MoveHistory::Step step = history_.next(observation.moved, quiet);
    observation.state = step.state;
    observation.event = step.event;
  }
  observation.time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return observation;
}

MoveHistory::MoveHistory(const MonitorOptions& options)
    : confirm_frames_(std::max(1, options.confirm_frames)), quiet_frames_(std::max(1, options.quiet_frames)) {}

MoveHistory::Step MoveHistory::next(bool moved, bool quiet) {
  Step step;
  moved_run_ = moved ? moved_run_ + 1 : 0;
  if (!confirmed_) {
    if (moved_run_ >= confirm_frames_) {
      confirmed_ = true;
      step.event = true;
      quiet_run_ = 0;
      step.state = MonitorState::kMoved;
    } else {
      step.state = moved ? MonitorState::kSuspect : MonitorState::kStatic;
    }
  } else if (!moved && quiet) {
    // Back where the reference was (the camera was put back): nothing to recalibrate.
    confirmed_ = false;
    step.state = MonitorState::kStatic;
  } else {
    quiet_run_ = quiet ? quiet_run_ + 1 : 0;
    step.state = quiet_run_ >= quiet_frames_ ? MonitorState::kSettled : MonitorState::kMoved;
  }
  return step;
}

void MoveHistory::reset() {
  moved_run_ = 0;
  quiet_run_ = 0;
  confirmed_ = false;
}

}  // namespace recal
