// Recalibrates a bumped camera: the reference recording taken at calibration time, one current frame, a verdict.
//
//   recalibrate REFERENCE_DIR CURRENT_DIR      recordings in format v1 (`recal simulate --scenario camera-bump`)
// Exit code 0 when accepted, 1 when rejected, 2 for bad input.
#include <cstdio>
#include <iostream>

#include "recal/core/error.hpp"
#include "recal/io/recording.hpp"
#include "recal/pipeline/recalibrator.hpp"
#include "recal/pipeline/reference_recording.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: recalibrate REFERENCE_DIR CURRENT_DIR\n");
    return 2;
  }
  try {
    // The reference model is built once per calibration (median depth, normals, keypoints) and serves every
    // recalibration after it; the recalibrator shares it.
    const recal::RecordingReader reference(argv[1]);
    const auto model = recal::load_reference_model(reference, std::nullopt, recal::ReferenceOptions{});

    const recal::RecordingReader current(argv[2]);
    recal::check_same_camera(model->calibration(), current.calibration(), argv[2]);
    const recal::Frame frame = current.read_frame(current.frame_indices().front());

    const recal::Recalibrator recalibrator(model);
    const recal::RecalibrationResult result = recalibrator.recalibrate(frame);

    std::printf("%s: %s\n", result.accepted ? "accepted" : "rejected", result.explanation.c_str());
    std::printf("motion %.2f mm, %.3f deg, 95%% bounds %.2f mm, %.3f deg\n", 1e3 * result.translation_change_m,
                result.rotation_change_deg, 1e3 * result.translation_bound_m, result.rotation_bound_deg);
    if (result.accepted) {
      std::cout << "new T_world_camera:\n" << result.T_world_camera.matrix() << '\n';
    } else {
      std::printf("reason: %s\n", recal::to_string(result.reason).c_str());
    }
    return result.accepted ? 0 : 1;
  } catch (const recal::Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
}
