#pragma once
// `generalization`: the verdict on data recal's built-in scenes did not make, reported per family. A gate or a
// default fitted on the simulator is a hypothesis; this is where it meets frames it was not fitted on.
//
// Families (each case run with IR keypoints where the frames have IR, and again without IR):
//   re-seen <dataset>    every shared real dataset's frames (7-Scenes, TUM fr1/xyz, Redwood living room, the Azure
//                        Kinect recording) re-seen from a camera moved by a seeded bump (sim/reseen_frame.hpp:
//                        forward warp through the lens with a z-buffer, cracks filled only on one surface, fresh
//                        sensor noise); small bumps of 1.5-5 cm / 0.6-3 deg and large ones of 9-19 cm / 1.5-10 deg;
//                        the truth is exact
//   procedural cells     seeded work cells (sim/procedural_cell.hpp: benches, 0-15 objects, shelves and walls or
//                        not, camera 0.6-2.5 m up, tilted 20 deg to straight down, people), the camera bumped up to
//                        20 cm / 10 deg or the bench shifted up to 20 cm / 10 deg
//   unmoved cells        the same cells with nothing moved (people may differ): accepted within 0.3 mm
//   degenerate cells     a bare table filling the view, a floor alone, a long extrusion: refused as `degenerate`
//   rearranged benches   objects on the bench moved, added or removed between the frames, camera bumped up to
//                        5 cm / 3 deg or not: a result accepted must be right (the room and the bench may pin the
//                        camera; the moved objects must not)
//   dataset pairs        real pairs with the dataset's own truth (TUM fr1/xyz, 7-Scenes 150 -> 151..174), judged
//                        within 5 mm / 0.25 deg plus the truth's own error (TUM: none added; 7-Scenes, KinectFusion
//                        poses: 1 cm / 0.5 deg)
//
// Per family: success (accepted within the family's tolerance), accepted and wrong, rejections by reason, the share
// of accepted results whose true error lies within the verdict's reported 95 % bound, error and time percentiles.
//
// Outputs (in <out>/generalization/): generalization.csv (one row per run), summary.md. `quick`: a few cases per
// family, for the tests.

#include <filesystem>

#include "recal/lab/experiment.hpp"

namespace recal::experiments {

/// The experiment (see the file comment); registered as "generalization".
ExperimentOutput run_generalization(const ExperimentOptions& options, const std::filesystem::path& directory);

}  // namespace recal::experiments
