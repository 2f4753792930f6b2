#include <gtest/gtest.h>

#include <iostream>

#include "recal/pipeline/recalibrator.hpp"
#include "recal/sim/scenario.hpp"

namespace recal {
namespace {

TEST(Probe, CameraBump) {
  for (const char* name : {"camera-bump", "bench-shift", "people", "keypoints-x", "full"}) {
    const sim::ScenarioResult s = sim::make_scenario(name, "", 3);
    std::vector<Frame> ref_frames;
    for (const auto& f : s.reference.frames) ref_frames.push_back(f.frame);
    const ReferenceModel model(s.reference.calibration, ref_frames, ReferenceOptions{});
    const Recalibrator recal(model);
    const RecalibrationResult r = recal.recalibrate(s.current.frames[0].frame);
    const double et = translation_distance_m(r.T_reference_current, s.T_reference_current);
    const double er = rad_to_deg(rotation_distance_rad(r.T_reference_current, s.T_reference_current));
    const double ect = translation_distance_m(r.T_reference_current_coarse, s.T_reference_current);
    std::cout << name << " " << s.spec.variant << ": accepted " << r.accepted << " " << to_string(r.reason) << " ("
              << r.explanation << ") mode " << to_string(r.mode) << " coarse " << to_string(r.coarse_source) << " inl "
              << r.keypoint_inliers << " coarse_err " << ect * 1e3 << " mm; err " << et * 1e3 << " mm " << er
              << " deg; true motion " << s.T_reference_current.translation().norm() << " m; fine "
              << to_string(r.fine.status) << " it " << r.fine.iterations << "; ms total " << r.timings.total_ms
              << " prep " << r.timings.prepare_ms << " coarse " << r.timings.coarse_ms << " fine "
              << r.timings.fine_ms << " verdict " << r.timings.verdict_ms << " room agreement " << r.room_at_identity.agreement() << " tiles "
              << r.room_at_identity.tile_agreement() << " compared " << r.room_at_identity.compared << "\n";
  }
}

}  // namespace
}  // namespace recal
