#include "recal/pipeline/verdict_advice.hpp"

namespace recal {

std::string next_step(RejectReason reason) {
  switch (reason) {
    case RejectReason::kNone:
      return "";
    case RejectReason::kTooFewPoints:
      return "Check that the camera sees the cell (lens uncovered, nothing right in front of it, depth stream "
             "running: recal info on the current recording shows its valid pixels), then recalibrate again.";
    case RejectReason::kCoarseFailed:
      return "Let the IR keypoints run (no --no-keypoints) or give a rough starting pose with --init or --gravity; "
             "when the bench moved, check with recal info that workspace_world holds the bench.";
    case RejectReason::kNotConverged:
      return "Recalibrate on a frame taken after the scene has settled (recal monitor --recalibrate waits for "
             "that) and give a starting pose with --init or --gravity when the keypoints do not find one.";
    case RejectReason::kDegenerate:
      return "Put a few fixed objects with edges and height in the camera's view, more than one (a bare flat table "
             "lets the camera slide and turn unseen; one object alone may have moved), capture a new reference, and "
             "recalibrate again.";
    case RejectReason::kLowOverlap:
      return "Clear what covers the view, or, if the camera now looks elsewhere, turn it back towards the cell "
             "or capture a new reference from where it is and set its pose with recal calibration set.";
    case RejectReason::kDisagreement:
      return "Recalibrate on a frame without people or new objects in view, after the scene has settled; if the "
             "cell itself was rearranged, capture a new reference; if the bench alone fits another pose, the bench "
             "moved and auto mode could not pin it alone: --mode bench-moved says what its shape lacks.";
    case RejectReason::kHighResidual:
      return "Check the lens for dirt or condensation and let the sensor warm up, then recalibrate again; if the "
             "cell was rearranged, capture a new reference.";
    case RejectReason::kUncertain:
      return "Put a few more fixed objects with edges in view and combine more reference frames "
             "(--reference-frames), or, if the cell needs less, raise the tolerance (--tolerance-mm, "
             "--tolerance-deg or calibration.json's tolerance).";
    case RejectReason::kMotionTooLarge:
      return "Move the camera back roughly to where it was, or capture a new reference from where it is and set "
             "its pose with recal calibration set.";
    case RejectReason::kAmbiguous:
      return "Let the IR keypoints run (no --no-keypoints), or give a starting pose with --init or --gravity, so "
             "that an independent estimate picks one of the poses that explain the frames.";
  }
  return "";
}

}  // namespace recal
