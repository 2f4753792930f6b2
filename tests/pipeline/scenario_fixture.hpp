#pragma once
// Simulated work-cell scenarios turned into what the pipeline consumes: a reference model and a current frame.

#include <memory>
#include <string>
#include <vector>

#include "recal/core/pose.hpp"
#include "recal/pipeline/reference_model.hpp"
#include "recal/sim/scenario.hpp"

namespace recal::testing {

struct PipelineScenario {
  sim::ScenarioResult scenario;
  std::shared_ptr<const ReferenceModel> reference;

  const Frame& current(std::size_t k = 0) const { return scenario.current.frames[k].frame; }
  const Eigen::Isometry3d& truth() const { return scenario.T_reference_current; }
};

inline std::vector<Frame> frames_of(const sim::SimulatedRecording& recording) {
  std::vector<Frame> frames;
  for (const auto& f : recording.frames) frames.push_back(f.frame);
  return frames;
}

inline PipelineScenario make_pipeline_scenario(const std::string& name, const std::string& variant = "",
                                               std::uint64_t seed = 1, const ReferenceOptions& options = {}) {
  PipelineScenario s;
  s.scenario = sim::make_scenario(name, variant, seed);
  s.reference = std::make_shared<const ReferenceModel>(s.scenario.reference.calibration,
                                                       frames_of(s.scenario.reference), options);
  return s;
}

/// Translation error [m] and rotation error [deg] of an estimate against the truth.
inline double translation_error_m(const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth) {
  return translation_distance_m(estimate, truth);
}
inline double rotation_error_deg(const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth) {
  return rad_to_deg(rotation_distance_rad(estimate, truth));
}

}  // namespace recal::testing
