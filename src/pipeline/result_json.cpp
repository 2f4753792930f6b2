#include "recal/pipeline/result_json.hpp"

#include "recal/io/calibration_io.hpp"

namespace recal {

namespace {

nlohmann::json matrix6_to_json(const Matrix6d& M) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 6; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < 6; ++c) row.push_back(M(r, c));
    rows.push_back(row);
  }
  return rows;
}

nlohmann::json vector_to_json(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

}  // namespace

nlohmann::json to_json(const RecalibrationResult& r) {
  const ConsistencyCounts& c = r.consistency;
  return {
      {"status", r.accepted ? "accepted" : "rejected"},
      {"reason", to_string(r.reason)},
      {"explanation", r.explanation},
      {"mode", to_string(r.mode)},
      {"T_reference_current", pose_to_json(r.T_reference_current)},
      {"T_world_camera", pose_to_json(r.T_world_camera)},
      {"unchanged", r.unchanged},
      {"translation_change_m", r.translation_change_m},
      {"rotation_change_deg", r.rotation_change_deg},
      {"confidence",
       {{"fitness", r.fine.fitness},
        {"inlier_rmse_m", r.fine.inlier_rmse_m},
        {"expected_noise_m", r.expected_noise_m},
        {"measured_noise_scale", r.measured_noise_scale},
        {"covariance_6x6", matrix6_to_json(r.uncertainty.covariance)},
        {"translation_sigma_m", r.translation_sigma_m},
        {"rotation_sigma_deg", r.rotation_sigma_deg},
        {"translation_bound_m", r.translation_bound_m},
        {"rotation_bound_deg", r.rotation_bound_deg},
        {"weakest_translation_world", vector_to_json(r.weakest_translation_world)},
        {"weakest_rotation_axis_world", vector_to_json(r.weakest_rotation_axis_world)},
        {"tolerance", {{"translation_m", r.tolerance.translation_m}, {"rotation_deg", r.tolerance.rotation_deg}}},
        {"planar_patches", r.planar_patches},
        {"agreeing_patches", r.agreeing_patches},
        {"systematic_sigma_m", r.systematic_sigma_m},
        {"refinement_steps", r.refinement_steps},
        {"without_one_surface_bound_m", r.without_one_surface_bound_m},
        {"without_one_surface_bound_deg", r.without_one_surface_bound_deg},
        {"depth_agreement", c.agreement()},
        {"bench_alone", {{"distance_m", r.bench_distance_m}, {"distance_deg", r.bench_distance_deg},
                         {"chi_square_increase", r.bench_chi_square_increase}}},
        {"tile_agreement", c.tile_agreement()},
        {"compared_points", c.compared},
        {"consistent_points", c.consistent},
        {"near_misses", c.near_miss},
        {"unrelated_points", c.unrelated}}},
      {"coarse",
       {{"source", to_string(r.coarse_source)},
        {"keypoint_status", to_string(r.keypoint_status)},
        {"keypoint_inliers", r.keypoint_inliers},
        {"keypoint_detector", r.keypoint_detector},
        {"geometry_status", to_string(r.geometry_status)},
        {"T_reference_current", pose_to_json(r.T_reference_current_coarse)}}},
      {"second_search",
       {{"ran", r.second_search},
        {"distance_m", r.second_search_distance_m},
        {"distance_deg", r.second_search_distance_deg},
        {"consistent_share", r.second_search_consistent_share},
        {"chi_square_increase", r.second_search_chi_square_increase},
        {"rival", r.second_search_agrees}}},
      {"fine",
       {{"status", to_string(r.fine.status)},
        {"criterion", to_string(r.fine.criterion)},
        {"iterations", r.fine.iterations},
        {"num_correspondences", r.fine.num_correspondences},
        {"num_inliers", r.fine.num_inliers},
        {"mse_m2", r.fine.mse_m2}}},
      {"timings_ms",
       {{"total", r.timings.total_ms},
        {"prepare", r.timings.prepare_ms},
        {"coarse", r.timings.coarse_ms},
        {"mode", r.timings.mode_ms},
        {"fine", r.timings.fine_ms},
        {"verdict", r.timings.verdict_ms}}},
  };
}

nlohmann::json to_json(const MonitorObservation& o) {
  return {{"frame", o.frame_index},
          {"state", to_string(o.state)},
          {"moved", o.moved},
          {"event", o.event},
          {"translation_m", o.translation_m},
          {"rotation_deg", o.rotation_deg},
          {"z_score", o.z_score},
          {"agreement", o.counts.agreement()},
          {"samples", o.samples},
          {"time_ms", o.time_ms}};
}

}  // namespace recal
