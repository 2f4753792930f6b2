"""Recalibrates a bumped camera: the reference recording (taken at calibration time) against a current one.

    python3 recalibrate.py REFERENCE CURRENT [--out REFERENCE/calibration.json]
"""
import argparse

import numpy as np

import recal

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("reference", help="recording taken when the cell was calibrated")
parser.add_argument("current", help="recording with the current frame (its first)")
parser.add_argument("--out", help="calibration.json to update when accepted (its history is kept)")
args = parser.parse_args()

recalibrator = recal.Recalibrator.from_recording(args.reference)
current = recal.Recording(args.current)
frame = current.read_frame(current.frame_indices[0])
result = recalibrator.recalibrate(frame.depth, frame.ir, index=frame.index)

if not result.accepted:
    print(f"REJECTED ({result.reason}): {result.explanation}")
    print("next step:", result.next_step)
    raise SystemExit(1)
print(f"ACCEPTED: {result.explanation}")
np.set_printoptions(precision=6, suppress=True)
print("new T_world_camera =\n", result.T_world_camera)
print(f"motion {1000 * result.translation_change_m:.2f} mm, {result.rotation_change_deg:.3f} deg")
if args.out:
    kept = recalibrator.write_calibration(result, args.out, current_recording=args.current)
    print(f"written to {args.out}" + (f" (the previous one is kept as {kept})" if kept else ""))
