"""recal.Reference, recal.Recalibrator and recal.BumpMonitor: the same results as the CLI, the reference kept alive,
calibrations written through the store, and the GIL released while recalibrating."""

import gc
import json
import shutil

import numpy as np
import pytest

import recal
from conftest import pose_distance, run_cli, run_cli_json
from test_registration import count_wakeups_during


def frames_of(scenario):
    return scenario.reference.frames[0], scenario.current.frames[0]


def test_a_bump_is_accepted_with_the_true_motion(bumped_cell):
    scenario, _ = bumped_cell
    reference, current = frames_of(scenario)
    recalibrator = recal.Recalibrator(reference.depth, reference.ir, scenario.reference.calibration)
    result = recalibrator.recalibrate(current.depth, current.ir)
    assert result.accepted and result.status == "accepted" and result.reason == "none" and result.next_step is None
    translation_m, rotation_deg = pose_distance(result.T_reference_current, scenario.T_reference_current)
    assert translation_m < 1e-3 and rotation_deg < 0.05
    assert np.allclose(result.T_world_camera, scenario.reference.calibration.T_world_camera @ result.T_reference_current)
    assert result.confidence["translation_bound_m"] <= result.confidence["tolerance"]["translation_m"]
    assert result["coarse"]["source"] == "keypoints" and "coarse" in result
    assert result.registration.converged or result.registration.status == "max_iterations"
    assert "accepted" in repr(result)


def test_the_fields_and_the_pose_are_those_of_the_cli(bumped_cell):
    _, directory = bumped_cell
    cli = run_cli_json("recalibrate", "--reference", directory / "reference", "--current", directory / "current",
                       "--json")
    recalibrator = recal.Recalibrator.from_recording(str(directory / "reference"))
    current = recal.Recording(str(directory / "current")).read_frame(0)
    ours = recalibrator.recalibrate(current.depth, current.ir).to_dict()
    # The CLI adds what only it knows: the recording it read, the dataset's truth, where its reference model came
    # from (the saved copy beside the calibration), what it wrote.
    cli_only = {"current", "ground_truth", "reference_model"}
    assert set(cli) - set(ours) == cli_only
    assert set(ours) == set(cli) - cli_only
    # The same computation, bit for bit: every field but the times.
    for key in set(ours) - {"timings_ms"}:
        assert ours[key] == cli[key], key
    assert set(cli["timings_ms"]) - set(ours["timings_ms"]) == {"reference_model"}


def test_a_calibration_written_from_python_is_the_one_the_cli_writes(bumped_cell, tmp_path):
    _, directory = bumped_cell
    reference, current_dir = str(directory / "reference"), str(directory / "current")
    for name in ("cli", "python"):
        (tmp_path / name).mkdir()
        shutil.copy(directory / "reference" / "calibration.json", tmp_path / name / "calibration.json")
    run_cli("recalibrate", "--reference", reference, "--current", current_dir, "--out",
            tmp_path / "cli" / "calibration.json", check=0)
    recalibrator = recal.Recalibrator.from_recording(reference)
    result = recalibrator.recalibrate(recal.Recording(current_dir).read_frame(0).depth,
                                      recal.Recording(current_dir).read_frame(0).ir)
    history = recalibrator.write_calibration(result, str(tmp_path / "python" / "calibration.json"),
                                             current_recording=current_dir)
    assert history is not None and "calibration_history" in history
    written = (tmp_path / "python" / "calibration.json").read_bytes()
    assert written == (tmp_path / "cli" / "calibration.json").read_bytes()
    record = recal.Calibration.load(str(tmp_path / "python" / "calibration.json")).recalibration
    assert record["current_recording"] == current_dir and record["reference_recording"] == reference
    updated = recalibrator.updated_calibration(result, current_recording=current_dir)
    assert np.allclose(updated.T_world_camera, result.T_world_camera, atol=1e-12)  # re-orthonormalised


def test_the_recalibrator_keeps_its_reference_alive(bumped_cell):
    scenario, _ = bumped_cell
    reference_frame, current = frames_of(scenario)
    reference = recal.Reference(reference_frame.depth.copy(), reference_frame.ir.copy(),
                                scenario.reference.calibration.copy())
    recalibrator = recal.Recalibrator(reference)
    monitor = recal.BumpMonitor(recalibrator.reference)
    del reference
    gc.collect()
    assert recalibrator.recalibrate(current.depth, current.ir).accepted
    assert monitor.observe(reference_frame.depth, reference_frame.ir).state == "static"
    del recalibrator
    gc.collect()
    assert monitor.observe(current.depth, current.ir).moved


def test_the_reference_is_anchored_at_its_capture_pose(bumped_cell):
    scenario, _ = bumped_cell
    frame = scenario.reference.frames[0]
    reference = recal.Reference(np.stack([frame.depth, frame.depth]), np.stack([frame.ir, frame.ir]),
                                scenario.reference.calibration, keypoints=False)
    anchor = reference.calibration.reference
    assert anchor["frame_checksum"] == frame.checksum()
    assert np.allclose(anchor["T_world_camera"], scenario.reference.calibration.T_world_camera)
    assert reference.depth.shape == (424, 512) and not reference.has_keypoints
    assert reference.median_depth_m > 0.5


def test_a_rejection_is_a_status_with_its_next_step(bumped_cell, tmp_path):
    scenario, _ = bumped_cell
    reference, _ = frames_of(scenario)
    recalibrator = recal.Recalibrator(reference.depth, reference.ir, scenario.reference.calibration)
    result = recalibrator.recalibrate(np.zeros((424, 512), np.uint16))
    assert not result.accepted and result.reason == "too_few_points"
    assert "Check that the camera sees the cell" in result.next_step
    with pytest.raises(recal.UsageError, match="rejected"):
        recalibrator.write_calibration(result, str(tmp_path / "calibration.json"))
    assert not (tmp_path / "calibration.json").exists()


def test_options_reach_the_pipeline(bumped_cell):
    scenario, _ = bumped_cell
    reference, current = frames_of(scenario)
    calibration = scenario.reference.calibration
    guided = recal.Recalibrator(reference.depth, reference.ir, calibration, init=scenario.T_reference_current,
                                tolerance_m=0.002, tolerance_deg=0.1, mode="camera-moved")
    result = guided.recalibrate(current.depth, current.ir)
    assert result.coarse["source"] == "initial-guess" and result.mode == "camera-moved"
    assert result.confidence["tolerance"] == {"translation_m": 0.002, "rotation_deg": 0.1}
    no_box = calibration.copy()
    no_box.workspace_world = None
    with pytest.raises(recal.UsageError, match="workspace"):
        recal.Recalibrator(reference.depth, None, no_box, mode="bench-moved")
    with pytest.raises(recal.UsageError, match="mode"):
        recal.Recalibrator(reference.depth, None, calibration, mode="sideways")


def test_the_monitor_sees_the_bump_and_counts_frames(bumped_cell):
    scenario, _ = bumped_cell
    reference, current = frames_of(scenario)
    monitor = recal.BumpMonitor(reference.depth, reference.ir, scenario.reference.calibration)
    assert monitor.samples > 1000
    states = [monitor.observe(f.depth, f.ir) for f in (reference, current, current, current, current)]
    assert [o.state for o in states] == ["static", "suspect", "moved", "moved", "settled"]
    assert [o.frame for o in states] == [0, 1, 2, 3, 4] and states[2].event
    assert states[1].translation_m > 0.05 or states[1].moved
    assert set(states[0].keys()) >= {"frame", "state", "moved", "event", "translation_m", "rotation_deg", "z_score"}
    assert json.loads(json.dumps(states[0].to_dict()))["state"] == "static"
    monitor.reset()
    assert monitor.observe(reference.depth, reference.ir, index=40).frame == 40


def test_the_gil_is_released_while_recalibrating(bumped_cell):
    scenario, _ = bumped_cell
    reference, current = frames_of(scenario)
    recalibrator = recal.Recalibrator(reference.depth, reference.ir, scenario.reference.calibration)
    during, elapsed = count_wakeups_during(lambda: [recalibrator.recalibrate(current.depth, current.ir)
                                                    for _ in range(3)])
    assert during >= 10, f"the ticker ran {during} times during {elapsed:.3f} s of recalibration"
