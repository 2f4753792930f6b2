"""recal.Calibration, recal.Recording, recal.Frame, point cloud files, the depth helpers and the simulator."""

import json

import numpy as np
import pytest

import recal
from conftest import pose_distance, rigid, shared_data


def kinect_like(**fields):
    return recal.Calibration(512, 424, 365.5, 365.5, 254.9, 205.4, **fields)


def test_a_calibration_round_trips_through_its_file_bit_for_bit(tmp_path):
    c = kinect_like(T_world_camera=rigid([1, 0.2, 0], 167.9, [0.1, -0.2, 1.4]), depth_range_m=(0.5, 4.5),
                    workspace_world=([-0.8, -0.4, -0.05], [0.8, 0.4, 0.5]),
                    distortion={"k1": 0.09, "k2": -0.27, "p1": 0, "p2": 0, "k3": 0.09},
                    parent_frame="base_link", child_frame="kinect2_ir_optical_frame")
    c.tolerance = (0.002, 0.1)
    c.keypoint_detector = "orb"
    path = tmp_path / "calibration.json"
    c.save(str(path))
    back = recal.Calibration.load(str(path))
    assert back.file == str(path) and c.file is None
    assert np.array_equal(back.T_world_camera, c.T_world_camera)
    assert back.to_dict() == c.to_dict()
    assert (back.parent_frame, back.child_frame) == ("base_link", "kinect2_ir_optical_frame")
    assert back.depth_range_m == (0.5, 4.5) and back.tolerance == (0.002, 0.1)
    assert np.array_equal(back.workspace_world[1], [0.8, 0.4, 0.5])
    assert back.distortion["k2"] == -0.27
    assert np.array_equal(back.K, [[365.5, 0, 254.9], [0, 365.5, 205.4], [0, 0, 1]])
    assert json.loads(path.read_text())["child_frame"] == "kinect2_ir_optical_frame"
    assert recal.Calibration.from_dict(c.to_dict()).to_dict() == c.to_dict()


def test_frame_names_have_documented_defaults():
    c = kinect_like()
    assert (c.parent_frame, c.child_frame) == ("world", "camera_depth_optical_frame")
    assert "parent_frame" not in c.to_dict()
    c.child_frame = "cell/camera"
    assert c.to_dict()["child_frame"] == "cell/camera"
    c.child_frame = None
    assert c.child_frame == "camera_depth_optical_frame"


def test_a_recording_gives_its_frames_as_uint16_views_and_metres(bumped_cell):
    scenario, directory = bumped_cell
    recording = recal.Recording(str(directory / "current"))
    assert len(recording) == 1 and recording.frame_indices == [0] and recording.has_ir
    frame = recording.read_frame(0)
    assert frame.depth.dtype == np.uint16 and frame.depth.shape == (424, 512)
    assert frame.ir.dtype == np.uint16 and frame.color is None
    assert frame.depth.base is not None, "a view of the frame's pixels, not a copy"
    assert np.array_equal(frame.depth, scenario.current.frames[0].depth)
    assert frame.checksum() == scenario.current.frames[0].checksum()
    metres = recording.read_depth_m(0)
    calibration = recording.calibration
    valid = frame.depth != 0
    assert metres.dtype == np.float32
    assert np.allclose(metres[valid], frame.depth[valid] * calibration.depth_scale_m)
    assert np.isnan(metres[~valid]).all()
    assert np.array_equal(recal.depth_m(frame.depth, calibration), metres, equal_nan=True)
    assert [f.index for f in recording] == [0]
    assert np.allclose(recording.ground_truth[0], scenario.current.truth[0])


def test_backprojection_gives_the_organized_cloud_in_camera_or_world_frame(bumped_cell):
    scenario, _ = bumped_cell
    frame = scenario.reference.frames[0]
    calibration = scenario.reference.calibration
    camera = recal.backproject(frame.depth, calibration)
    world = recal.backproject(frame.depth, calibration, T=calibration.T_world_camera)
    assert camera.shape == (424, 512, 3) and camera.dtype == np.float32
    valid = np.isfinite(camera[..., 2])
    assert np.array_equal(valid, frame.depth > 0)
    assert np.allclose(camera[valid][:, 2], frame.depth[valid] * calibration.depth_scale_m, atol=1e-6)
    T = calibration.T_world_camera
    assert np.allclose(world[valid], camera[valid] @ T[:3, :3].T + T[:3, 3], atol=1e-5)


def test_frames_and_recordings_written_from_python_read_back(tmp_path):
    c = recal.Calibration(64, 48, 50, 50, 31.5, 23.5)
    depth = np.arange(64 * 48, dtype=np.uint16).reshape(48, 64)
    ir = (depth * 3).astype(np.uint16)
    writer = recal.RecordingWriter(str(tmp_path / "rec"), c)
    for index in range(3):
        writer.write_frame(recal.Frame(depth + index, ir, index=index))
    recording = recal.Recording(str(tmp_path / "rec"))
    assert recording.frame_indices == [0, 1, 2]
    back = recording.read_frame(2)
    assert np.array_equal(back.depth, depth + 2) and np.array_equal(back.ir, ir)


def test_point_cloud_files_read_and_write(tmp_path):
    cloud = recal.read_point_cloud(str(shared_data("pcl_bunny/bun0.pcd")))
    assert len(cloud) == 397 and cloud.points.dtype == np.float32 and cloud.normals.shape == (397, 3)
    for name in ("out.ply", "out.pcd"):
        recal.write_point_cloud(str(tmp_path / name), cloud.points, cloud.normals)
        back = recal.read_point_cloud(str(tmp_path / name))
        assert np.array_equal(back.points, cloud.points) and np.array_equal(back.normals, cloud.normals)
    milk = recal.read_point_cloud(str(shared_data("pcl_bunny/milk_color.pcd")))
    assert len(milk) == 13704 and milk.colors.dtype == np.uint8


def test_the_simulator_renders_a_scenario_with_its_truth(tmp_path):
    s = recal.simulate("camera-bump", "tx=0.05,rz_deg=3", seed=2, frames=2, out=str(tmp_path / "cell"))
    assert s.name == "camera-bump" and len(s.reference) == 2 and len(s.current) == 2
    assert pose_distance(np.eye(4), s.T_reference_current) == pytest.approx((0.05, 3.0))
    assert s.reference.frames[0].depth.shape == (424, 512)
    assert s.current.people_masks[0].dtype == np.uint8
    T = np.linalg.inv(s.reference.truth[0]) @ s.current.truth[0]
    assert np.allclose(T, s.T_reference_current)
    assert (tmp_path / "cell" / "reference" / "ground_truth.json").exists()
    assert "camera-bump" in recal.scenario_names() and "camera-bump" in recal.scenario_help()
    again = recal.simulate("camera-bump", "tx=0.05,rz_deg=3", seed=2, frames=2, num_threads=2)
    assert np.array_equal(again.current.frames[1].depth, s.current.frames[1].depth)
