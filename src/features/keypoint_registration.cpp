#include "recal/features/keypoint_registration.hpp"

#include <algorithm>
#include <cmath>

#include "recal/core/error.hpp"
#include "recal/features/cv_view.hpp"
#include "recal/features/feature_extractor.hpp"
#include "recal/features/tone_map.hpp"
#include "recal/registration/umeyama.hpp"
#include "stopwatch.hpp"

namespace recal {
namespace {

// Standard deviation [m] of one lifted keypoint at depth z: the sensor's axial depth noise (the calibration's
// model) and the lateral error of the keypoint position seen through the focal length.
double point_sigma_m(const DepthNoiseModel& noise, double z, double focal_px, double keypoint_sigma_px) {
  const double axial = noise.sigma_m(z);
  const double lateral = z * keypoint_sigma_px / focal_px;
  return std::sqrt(axial * axial + lateral * lateral);
}

double median(std::vector<double> values) {
  if (values.empty()) return 0;
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

void check_sizes(const Frame& frame, const Calibration& calibration) {
  const int w = calibration.camera.width, h = calibration.camera.height;
  if (!frame.depth.same_size(w, h)) {
    throw Error("keypoint registration: frame " + std::to_string(frame.index) + " depth is " +
                    std::to_string(frame.depth.width) + "x" + std::to_string(frame.depth.height) +
                    ", its calibration " + std::to_string(w) + "x" + std::to_string(h),
                ErrorKind::kBadInput);
  }
}

}  // namespace

void KeypointRegistrationOptions::validate() const {
  features.validate();
  matching.validate();
  flow.validate();
  lifting.validate();
  if (!(noise_scale > 0) || !std::isfinite(noise_scale)) {
    throw Error("keypoint registration: noise_scale must be positive", ErrorKind::kUsage);
  }
  if (!(keypoint_sigma_px >= 0) || !std::isfinite(keypoint_sigma_px)) {
    throw Error("keypoint registration: keypoint_sigma_px must be >= 0", ErrorKind::kUsage);
  }
  if (min_inliers < 3) throw Error("keypoint registration: min_inliers must be >= 3", ErrorKind::kUsage);
  if (refinement_rounds < 0) throw Error("keypoint registration: refinement_rounds must be >= 0", ErrorKind::kUsage);
}

std::string to_string(KeypointRegistrationStatus status) {
  switch (status) {
    case KeypointRegistrationStatus::kSuccess:
      return "success";
    case KeypointRegistrationStatus::kTooFewKeypoints:
      return "too_few_keypoints";
    case KeypointRegistrationStatus::kTooFewCorrespondences:
      return "too_few_correspondences";
    case KeypointRegistrationStatus::kTooFewInliers:
      return "too_few_inliers";
    case KeypointRegistrationStatus::kDegenerate:
      return "degenerate";
  }
  return "unknown";
}

std::string to_string(CorrespondenceSource source) {
  return source == CorrespondenceSource::kFlowTracks ? "flow" : "matches";
}

CorrespondenceSource correspondence_source_from_string(const std::string& name) {
  if (name == "matches") return CorrespondenceSource::kDescriptorMatches;
  if (name == "flow") return CorrespondenceSource::kFlowTracks;
  throw Error("keypoint registration: unknown correspondence source '" + name + "' (matches, flow)", ErrorKind::kUsage);
}

KeypointRegistration::KeypointRegistration(KeypointRegistrationOptions options) : options_(std::move(options)) {
  options_.validate();
  extractor_ = make_feature_extractor(options_.features);
}

cv::Mat KeypointRegistration::image_of(const Frame& frame, const Calibration& calibration, double& tone_map_ms) const {
  const int w = calibration.camera.width, h = calibration.camera.height;
  const bool use_ir = options_.image == KeypointImage::kIr || (options_.image == KeypointImage::kAuto && frame.ir);
  detail::Stopwatch watch;
  cv::Mat image8;
  if (use_ir) {
    if (!frame.ir) {
      throw Error("keypoint registration: frame " + std::to_string(frame.index) + " has no IR image",
                  ErrorKind::kBadInput);
    }
    if (!frame.ir->same_size(w, h)) throw Error("keypoint registration: IR image size differs from the calibration");
    image8 = tone_map(cv_view(*frame.ir), options_.features.effective_tone_map());
  } else {
    if (!frame.color) {
      throw Error("keypoint registration: frame " + std::to_string(frame.index) + " has no IR or colour image",
                  ErrorKind::kBadInput);
    }
    if (!frame.color->same_size(w, h)) {
      throw Error("keypoint registration: colour image size differs from the calibration");
    }
    const GrayImage gray = to_gray(*frame.color);
    image8 = equalize_if_requested(cv_view(gray).clone(), options_.features.effective_tone_map());
  }
  tone_map_ms = watch.lap_ms();
  return image8;
}

std::shared_ptr<const KeypointLifter> KeypointRegistration::lifter_for(
    const Calibration& calibration, const std::shared_ptr<const KeypointLifter>& hint) const {
  if (hint) {
    const Calibration& c = hint->calibration();
    if (c.camera == calibration.camera && c.depth_scale_m == calibration.depth_scale_m &&
        c.invalid_depth_values == calibration.invalid_depth_values && c.depth_range_m == calibration.depth_range_m) {
      return hint;
    }
  }
  return std::make_shared<const KeypointLifter>(calibration, options_.lifting);
}

KeypointFrame KeypointRegistration::prepare(const Frame& frame, const Calibration& calibration) const {
  return prepare_with(frame, calibration, nullptr);
}

KeypointFrame KeypointRegistration::prepare(const Frame& frame, const Calibration& calibration,
                                            const KeypointFrame& same_camera) const {
  return prepare_with(frame, calibration, &same_camera);
}

KeypointFrame KeypointRegistration::prepare_with(const Frame& frame, const Calibration& calibration,
                                                 const KeypointFrame* earlier) const {
  check_sizes(frame, calibration);
  KeypointFrame out;
  out.calibration = calibration;
  double tone_map_ms = 0;
  out.image8 = image_of(frame, calibration, tone_map_ms);
  const Features all = extractor_->extract(out.image8, cv::Mat(), earlier ? earlier->detection_hint : DetectionHint{});
  out.detected = static_cast<int>(all.size());
  const int kept = options_.features.max_features;
  if (kept > 0 && out.detected >= kept) {
    out.detection_hint.weakest_kept_response =
        std::min_element(all.keypoints.begin(), all.keypoints.end(), [](const cv::KeyPoint& a, const cv::KeyPoint& b) {
          return a.response < b.response;
        })->response;
  }
  out.lifter = lifter_for(calibration, earlier ? earlier->lifter : nullptr);
  out.lift_report = out.lifter->lift(frame.depth, all.keypoints);
  out.features = all.subset(out.lift_report.source_index);
  for (std::size_t i = 0; i < all.keypoints.size(); ++i) {
    if (out.lift_report.status[i] != LiftStatus::kLifted) out.unlifted.push_back(all.keypoints[i]);
  }
  out.points = out.lift_report.points;
  out.timings = all.timings;
  out.timings.tone_map_ms = tone_map_ms;
  out.lift_ms = out.lift_report.time_ms;
  return out;
}

KeypointRegistrationResult KeypointRegistration::estimate(const KeypointFrame& reference,
                                                          const KeypointFrame& current) const {
  if (options_.source != CorrespondenceSource::kDescriptorMatches) {
    throw Error("keypoint registration: flow tracking needs the current Frame, not a prepared one", ErrorKind::kUsage);
  }
  return match_prepared(reference, current);
}

KeypointRegistrationResult KeypointRegistration::match_prepared(const KeypointFrame& reference,
                                                                const KeypointFrame& current) const {
  detail::Stopwatch watch;
  KeypointRegistrationTimings timings;
  timings.tone_map_ms = current.timings.tone_map_ms;
  timings.detect_ms = current.timings.detect_ms;
  timings.describe_ms = current.timings.describe_ms;
  timings.lift_ms = current.lift_ms;
  std::vector<KeypointCorrespondence> pairs;
  const int needed = options_.min_inliers;
  if (static_cast<int>(reference.points.size()) >= needed && static_cast<int>(current.points.size()) >= needed) {
    const std::vector<cv::DMatch> matches = match_features(current.features, reference.features, options_.matching);
    pairs.reserve(matches.size());
    for (const cv::DMatch& m : matches) {
      KeypointCorrespondence c;
      c.reference_index = m.trainIdx;
      c.current_index = m.queryIdx;
      c.p_reference = reference.points[static_cast<std::size_t>(m.trainIdx)];
      c.p_current = current.points[static_cast<std::size_t>(m.queryIdx)];
      c.pixel_reference = reference.features.keypoints[static_cast<std::size_t>(m.trainIdx)].pt;
      c.pixel_current = current.features.keypoints[static_cast<std::size_t>(m.queryIdx)].pt;
      pairs.push_back(c);
    }
  }
  timings.correspond_ms = watch.lap_ms();
  KeypointRegistrationResult result = solve(reference, std::move(pairs), static_cast<int>(current.points.size()), timings);
  // The current frame's own preparation counts too (estimate(reference, Frame) measures it directly).
  result.timings.total_ms = current.timings.total_ms() + current.lift_ms + timings.correspond_ms +
                            result.timings.ransac_ms + result.timings.refine_ms;
  return result;
}

KeypointRegistrationResult KeypointRegistration::estimate(const KeypointFrame& reference, const Frame& current,
                                                          const Calibration& current_calibration) const {
  if (options_.source == CorrespondenceSource::kDescriptorMatches) {
    detail::Stopwatch watch;
    const KeypointFrame prepared = prepare_with(current, current_calibration, &reference);
    KeypointRegistrationResult result = match_prepared(reference, prepared);
    result.timings.total_ms = watch.lap_ms();
    return result;
  }
  // Flow tracks: the reference's lifted keypoints followed into the current image, lifted there.
  check_sizes(current, current_calibration);
  detail::Stopwatch watch, total;
  KeypointRegistrationTimings timings;
  const cv::Mat image8 = image_of(current, current_calibration, timings.tone_map_ms);
  if (image8.size() != reference.image8.size()) {
    throw Error("keypoint registration: flow tracking needs reference and current images of one size",
                ErrorKind::kBadInput);
  }
  watch.lap_ms();
  const std::vector<cv::Point2f> from = reference.features.points();
  const FlowTracks tracks = track_points(reference.image8, image8, from, options_.flow);
  timings.correspond_ms = watch.lap_ms();
  std::vector<int> tracked;
  std::vector<cv::Point2f> to;
  for (std::size_t i = 0; i < from.size(); ++i) {
    if (tracks.status[i] != TrackStatus::kTracked) continue;
    tracked.push_back(static_cast<int>(i));
    to.push_back(tracks.points[i]);
  }
  const LiftedKeypoints lifted = lifter_for(current_calibration, reference.lifter)->lift(current.depth, to);
  timings.lift_ms = watch.lap_ms();
  std::vector<KeypointCorrespondence> pairs;
  pairs.reserve(lifted.size());
  for (std::size_t k = 0; k < lifted.size(); ++k) {
    const int track = lifted.source_index[k];
    const int r = tracked[static_cast<std::size_t>(track)];
    KeypointCorrespondence c;
    c.reference_index = r;
    c.current_index = track;
    c.p_reference = reference.points[static_cast<std::size_t>(r)];
    c.p_current = lifted.points[k];
    c.pixel_reference = from[static_cast<std::size_t>(r)];
    c.pixel_current = to[static_cast<std::size_t>(track)];
    pairs.push_back(c);
  }
  KeypointRegistrationResult result = solve(reference, std::move(pairs), static_cast<int>(lifted.size()), timings);
  result.timings.total_ms = total.lap_ms();
  return result;
}

KeypointRegistrationResult KeypointRegistration::solve(const KeypointFrame& reference,
                                                       std::vector<KeypointCorrespondence> pairs,
                                                       int current_keypoints, KeypointRegistrationTimings timings) const {
  detail::Stopwatch watch;
  KeypointRegistrationResult result;
  result.reference_keypoints = static_cast<int>(reference.points.size());
  result.current_keypoints = current_keypoints;
  result.matched = static_cast<int>(pairs.size());
  result.correspondences = std::move(pairs);
  result.timings = timings;
  const int needed = options_.min_inliers;
  if (result.reference_keypoints < needed || result.current_keypoints < needed) {
    result.status = KeypointRegistrationStatus::kTooFewKeypoints;
    return result;
  }
  if (result.matched < needed) {
    result.status = KeypointRegistrationStatus::kTooFewCorrespondences;
    return result;
  }

  const std::vector<KeypointCorrespondence>& pairs_ref = result.correspondences;
  std::vector<Eigen::Vector3d> source, target;  // current -> reference
  std::vector<double> depths;
  source.reserve(pairs_ref.size());
  target.reserve(pairs_ref.size());
  for (const KeypointCorrespondence& c : pairs_ref) {
    source.push_back(c.p_current);
    target.push_back(c.p_reference);
    depths.push_back(c.p_reference.z());
  }
  const double focal = 0.5 * (reference.calibration.camera.fx + reference.calibration.camera.fy);
  const DepthNoiseModel& noise = reference.calibration.depth_noise;
  const double sigma = point_sigma_m(noise, median(depths), focal, options_.keypoint_sigma_px);
  RansacOptions ransac = options_.ransac;
  ransac.inlier_threshold_m = options_.noise_scale * std::sqrt(2.0) * sigma;
  ransac.min_inliers = needed;
  result.inlier_threshold_m = ransac.inlier_threshold_m;
  const RansacResult consensus = ransac_pose(source, target, ransac);
  result.ransac_iterations = consensus.iterations;
  result.timings.ransac_ms = watch.lap_ms();
  if (!consensus.success) {
    result.status = KeypointRegistrationStatus::kTooFewInliers;
    result.inliers = consensus.inliers;
    return result;
  }

  // Least squares on the inliers, each correspondence judged by the noise at its own two depths.
  Eigen::Isometry3d T = consensus.T_target_source;
  std::vector<std::uint32_t> inliers = consensus.inliers;
  for (int round = 0; round < options_.refinement_rounds; ++round) {
    std::vector<std::uint32_t> next;
    for (std::size_t i = 0; i < source.size(); ++i) {
      const double s_ref = point_sigma_m(noise, target[i].z(), focal, options_.keypoint_sigma_px);
      const double s_cur = point_sigma_m(noise, source[i].z(), focal, options_.keypoint_sigma_px);
      const double limit = options_.noise_scale * std::sqrt(s_ref * s_ref + s_cur * s_cur);
      if ((T * source[i] - target[i]).norm() <= limit) next.push_back(static_cast<std::uint32_t>(i));
    }
    if (static_cast<int>(next.size()) < needed) break;  // keep RANSAC's consensus rather than too few
    std::vector<Eigen::Vector3d> s, t;
    for (std::uint32_t i : next) {
      s.push_back(source[i]);
      t.push_back(target[i]);
    }
    Eigen::Isometry3d refined = T;
    if (!umeyama(s, t, {}, refined)) {
      result.status = KeypointRegistrationStatus::kDegenerate;
      result.inliers = next;
      result.timings.refine_ms = watch.lap_ms();
      return result;
    }
    const bool same = next == inliers;
    T = refined;
    inliers = std::move(next);
    if (same) break;
  }
  double sum2 = 0;
  for (std::uint32_t i : inliers) sum2 += (T * source[i] - target[i]).squaredNorm();
  result.T_reference_current = T;
  result.inliers = std::move(inliers);
  result.inlier_rmse_m = std::sqrt(sum2 / static_cast<double>(result.inliers.size()));
  result.status = KeypointRegistrationStatus::kSuccess;
  result.timings.refine_ms = watch.lap_ms();
  return result;
}

}  // namespace recal
