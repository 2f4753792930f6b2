"""recal export: each format parsed back with a real parser (YAML: PyYAML, URDF: xml.etree, the ROS 2 launch file:
Python's own parser) gives the calibration's T_world_camera to 1e-9, from the parent to the child frame, with the
direction stated; recalibrate --export writes the same beside calibration.json."""

import ast
import json
import shlex
import shutil
import xml.etree.ElementTree as ElementTree

import numpy as np
import pytest

import recal
from conftest import rigid, run_cli

yaml = pytest.importorskip("yaml")

POSES = {
    "cell": rigid([1, 0.05, 0.02], 167.9, [0.1, -0.2, 1.4]),
    "identity": np.eye(4),
    "half turn": rigid([0, 1, 1], 180, [-2.5, 0.0, 3.25]),  # quaternion w = 0
    "gimbal lock": rigid([0, 1, 0], 90, [0.3, 0.2, 0.1]) @ rigid([1, 0, 0], 20, [0, 0, 0]),
    "near gimbal lock": rigid([0, 1, 0], -89.9999, [0, 0, 1]) @ rigid([0, 0, 1], 33, [0, 0, 0]),
}


def quaternion_matrix(x, y, z, w):
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def rpy_matrix(roll, pitch, yaw):
    cr, sr, cp, sp, cy, sy = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def pose(R, t):
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, t
    return T


def publisher_pose(arguments):
    """(T, parent, child) from static_transform_publisher's flag arguments."""
    flags = dict(zip(arguments[::2], arguments[1::2]))
    assert len(flags) * 2 == len(arguments)
    q = [float(flags["--q" + k]) for k in "xyzw"]
    T = pose(quaternion_matrix(*q), [float(flags["--" + k]) for k in "xyz"])
    return T, flags["--frame-id"], flags["--child-frame-id"]


def parse_tf2_static(text):
    tree = ast.parse(text)  # a valid Python launch file
    node = next(n for n in ast.walk(tree) if isinstance(n, ast.Call) and getattr(n.func, "id", "") == "Node")
    keywords = {k.arg: ast.literal_eval(k.value) for k in node.keywords}
    assert (keywords["package"], keywords["executable"]) == ("tf2_ros", "static_transform_publisher")
    from_launch = publisher_pose(keywords["arguments"])
    command = next(line for line in text.splitlines() if "ros2 run tf2_ros static_transform_publisher" in line)
    words = shlex.split(command.lstrip("# "))
    from_command = publisher_pose(words[4:])
    assert np.array_equal(from_launch[0], from_command[0]) and from_launch[1:] == from_command[1:]
    return from_launch


def parse_urdf(text):
    robot = ElementTree.fromstring(text)
    joint = robot.find("joint")
    assert joint.get("type") == "fixed"
    origin = joint.find("origin")
    T = pose(rpy_matrix(*map(float, origin.get("rpy").split())), [float(v) for v in origin.get("xyz").split()])
    assert {link.get("name") for link in robot.findall("link")} == {joint.find("parent").get("link"),
                                                                     joint.find("child").get("link")}
    return T, joint.find("parent").get("link"), joint.find("child").get("link")


def parse_easy_handeye(text):
    data = yaml.safe_load(text)
    assert data["eye_on_hand"] is False
    t = data["transformation"]
    T = pose(quaternion_matrix(t["qx"], t["qy"], t["qz"], t["qw"]), [t["x"], t["y"], t["z"]])
    return T, data["robot_base_frame"], data["tracking_base_frame"]


def parse_json(text):
    data = json.loads(text)
    assert data["format"] == "recal-transform/1"
    T = np.array(data["T_parent_child"])
    assert np.allclose(pose(quaternion_matrix(*data["quaternion_xyzw"]), data["translation_m"]), T, atol=1e-12)
    assert np.allclose(pose(rpy_matrix(*data["rpy_rad"]), data["translation_m"]), T, atol=1e-12)
    return T, data["parent_frame"], data["child_frame"]


PARSERS = {"tf2-static": parse_tf2_static, "urdf": parse_urdf, "easy-handeye": parse_easy_handeye, "json": parse_json}


def calibration_file(tmp_path, T, **frames):
    c = recal.Calibration(512, 424, 365.5, 365.5, 254.9, 205.4, T_world_camera=T, **frames)
    path = tmp_path / "calibration.json"
    c.save(str(path))
    return path


@pytest.mark.parametrize("name", sorted(POSES))
@pytest.mark.parametrize("format", sorted(PARSERS))
def test_each_format_reads_back_to_the_calibrations_pose(tmp_path, format, name):
    path = calibration_file(tmp_path, POSES[name])
    text = run_cli("export", path, "--format", format, check=0).stdout
    T, parent, child = PARSERS[format](text)
    assert (parent, child) == ("world", "camera_depth_optical_frame")
    assert np.abs(T - recal.Calibration.load(str(path)).T_world_camera).max() < 1e-9
    assert "parent -> child, world -> camera_depth_optical_frame" in text


def test_frame_names_come_from_the_calibration_or_the_flags(tmp_path):
    path = calibration_file(tmp_path, POSES["cell"], parent_frame="base_link", child_frame="kinect2_ir_optical_frame")
    for format, parse in PARSERS.items():
        _, parent, child = parse(run_cli("export", path, "--format", format, check=0).stdout)
        assert (parent, child) == ("base_link", "kinect2_ir_optical_frame"), format
    _, parent, child = parse_urdf(run_cli("export", path.parent, "--format", "urdf", "--parent", "cell/world",
                                          check=0).stdout)
    assert (parent, child) == ("cell/world", "kinect2_ir_optical_frame")


def test_out_writes_the_file_atomically_and_prints_nothing(tmp_path):
    path = calibration_file(tmp_path, POSES["cell"])
    out = tmp_path / "exports" / "camera.urdf"
    out.parent.mkdir()
    result = run_cli("export", path, "--format", "urdf", "--out", out, check=0)
    assert result.stdout == "" and sorted(p.name for p in out.parent.iterdir()) == ["camera.urdf"]
    assert np.abs(parse_urdf(out.read_text())[0] - POSES["cell"]).max() < 1e-9


def test_bad_frame_names_and_formats_exit_two(tmp_path):
    path = calibration_file(tmp_path, POSES["cell"])
    bad = run_cli("export", path, "--format", "urdf", "--child", "camera--1", check=2)
    assert "child_frame must be a ROS frame name" in bad.stderr and bad.stdout == ""
    assert run_cli("export", path, "--format", "sdf").returncode == 2
    assert "does not exist" in run_cli("export", tmp_path / "none.json", "--format", "json", check=2).stderr


def test_calibration_set_stores_the_frame_names(bumped_cell, tmp_path):
    _, directory = bumped_cell
    reference = tmp_path / "reference"
    shutil.copytree(directory / "reference", reference)
    run_cli("calibration", "set", reference, "--parent-frame", "base_link", "--child-frame",
            "kinect2_ir_optical_frame", check=0)
    c = recal.Calibration.load(str(reference / "calibration.json"))
    assert (c.parent_frame, c.child_frame) == ("base_link", "kinect2_ir_optical_frame")
    assert "child_frame must be a ROS frame name" in run_cli("calibration", "set", reference, "--child-frame", "a b",
                                                             check=2).stderr


@pytest.mark.parametrize("format, suffix", [("tf2-static", ".launch.py"), ("easy-handeye", ".easy_handeye.yaml")])
def test_recalibrate_exports_beside_the_calibration_it_writes(bumped_cell, tmp_path, format, suffix):
    _, directory = bumped_cell
    out = tmp_path / "calibration.json"
    out.write_bytes((directory / "reference" / "calibration.json").read_bytes())
    result = json.loads(run_cli("recalibrate", "--reference", directory / "reference", "--current",
                                directory / "current", "--out", out, "--export", format, "--json", check=0).stdout)
    exported = tmp_path / ("calibration" + suffix)
    assert result["exported"] == str(exported)
    T, _, _ = PARSERS[format](exported.read_text())
    assert np.abs(T - recal.Calibration.load(str(out)).T_world_camera).max() < 1e-9


def test_recalibrate_export_needs_out(bumped_cell):
    _, directory = bumped_cell
    result = run_cli("recalibrate", "--reference", directory / "reference", "--current", directory / "current",
                     "--export", "urdf", check=2)
    assert "--export" in result.stderr and "--out" in result.stderr
