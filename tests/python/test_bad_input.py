"""Bad input raises a clear error with the library's message: recal.BadInputError (a ValueError) for arrays of
the wrong shape or dtype, NaN and malformed files, recal.UsageError (a ValueError) for settings that cannot work,
recal.RuntimeFailure (a RuntimeError) when the environment fails."""

import numpy as np
import pytest

import recal

GOOD = np.random.default_rng(3).uniform(-1, 1, (200, 3))


def test_the_exception_classes_and_their_attributes(tmp_path):
    assert issubclass(recal.BadInputError, recal.Error) and issubclass(recal.BadInputError, ValueError)
    assert issubclass(recal.UsageError, recal.Error) and issubclass(recal.UsageError, ValueError)
    assert issubclass(recal.RuntimeFailure, recal.Error) and issubclass(recal.RuntimeFailure, RuntimeError)
    path = tmp_path / "calibration.json"
    path.write_text('{"format": "recal-calibration/1", "camera": {"fx": null}}')
    with pytest.raises(recal.BadInputError) as caught:
        recal.Calibration.load(str(path))
    assert str(caught.value).startswith(f"[recal] {path}: ")
    assert caught.value.kind == "bad_input" and caught.value.file == str(path)
    with pytest.raises(recal.UsageError) as usage:
        recal.register(GOOD, GOOD, method="ransac")
    assert usage.value.kind == "usage" and usage.value.file is None


@pytest.mark.parametrize("bad, message", [
    (GOOD[:, :2], "shape (N, 3), got shape (200, 2)"),
    (GOOD.reshape(-1), "got shape (600,)"),
    (GOOD.astype(np.int64), "got dtype int64"),
    (GOOD.astype(np.float16), "got dtype float16"),
    (np.zeros((0, 3)), "has no points"),
    ("points.ply", "got str"),
    (None, "got NoneType"),
    (np.full((5, 3), 1e39), "not finite"),
])
def test_points_of_the_wrong_shape_or_dtype(bad, message):
    with pytest.raises(recal.BadInputError, match="source") as caught:
        recal.register(bad, GOOD)
    assert message in str(caught.value)


def test_nan_and_infinity_name_the_row():
    for value in (np.nan, np.inf):
        bad = GOOD.copy()
        bad[17, 2] = value
        with pytest.raises(recal.BadInputError, match="target row 17 is not finite"):
            recal.register(GOOD, bad)


def test_normals_must_match_the_points_and_be_unit():
    normals = np.tile([0.0, 0.0, 1.0], (200, 1))
    with pytest.raises(recal.BadInputError, match="one normal per point: 199 normals for 200 points"):
        recal.register(GOOD, GOOD, target_normals=normals[:199])
    with pytest.raises(recal.BadInputError, match="row 4 is not of unit length"):
        bad = normals.copy()
        bad[4] = [0, 0, 2]
        recal.register(GOOD, GOOD, target_normals=bad)
    with pytest.raises(recal.UsageError, match="the method needs normals"):
        recal.register(GOOD, GOOD, method="nicp", estimate_normals=False)


def test_the_initial_guess_must_be_rigid():
    with pytest.raises(recal.BadInputError, match="init must be a 4x4"):
        recal.register(GOOD, GOOD, init=np.eye(3))
    scaled = np.eye(4)
    scaled[0, 0] = 1.01
    with pytest.raises(recal.BadInputError, match="init.*rigid"):
        recal.register(GOOD, GOOD, init=scaled)
    nan = np.eye(4)
    nan[0, 3] = np.nan
    with pytest.raises(recal.BadInputError, match="init is not finite"):
        recal.register(GOOD, GOOD, init=nan)


def test_settings_that_cannot_work():
    with pytest.raises(recal.UsageError):
        recal.register(GOOD, GOOD, max_correspondence_distance=-1)
    with pytest.raises(recal.UsageError):
        recal.register(GOOD, GOOD, max_iterations=0)
    with pytest.raises(recal.UsageError, match="kernel"):
        recal.register(GOOD, GOOD, kernel="softl1")


@pytest.fixture(scope="module")
def small():
    calibration = recal.Calibration(64, 48, 50, 50, 31.5, 23.5)
    depth = np.full((48, 64), 1500, np.uint16)
    return calibration, depth


def test_depth_images_must_be_uint16_of_the_cameras_size(small):
    calibration, depth = small
    with pytest.raises(recal.BadInputError, match="uint16.*got dtype float64.*depth_scale_m"):
        recal.Recalibrator(depth.astype(np.float64), None, calibration)
    with pytest.raises(recal.BadInputError, match=r"shape \(height, width\), got shape \(48, 64, 1\)"):
        recal.depth_m(depth[..., None], calibration)
    with pytest.raises(recal.BadInputError, match="the depth image is 10x10 but the calibration's camera is 64x48"):
        recal.backproject(np.zeros((10, 10), np.uint16), calibration)
    recalibrator = recal.Recalibrator(depth, None, calibration, keypoints=False)
    with pytest.raises(recal.BadInputError, match="the depth image is 63x48 but the calibration's camera is 64x48"):
        recalibrator.recalibrate(np.zeros((48, 63), np.uint16))
    with pytest.raises(recal.BadInputError, match="ir must have depth's shape"):
        recalibrator.recalibrate(depth, np.zeros((10, 10), np.uint16))
    with pytest.raises(recal.BadInputError, match="one image per reference_depth image"):
        recal.Reference(np.stack([depth, depth]), depth, calibration)
    with pytest.raises(recal.UsageError, match="calibration must be a recal.Calibration"):
        recal.Recalibrator(depth)
    reference = recalibrator.reference
    with pytest.raises(recal.UsageError, match="with a recal.Reference"):
        recal.BumpMonitor(reference, depth)


def test_a_calibration_with_values_that_cannot_be_used():
    with pytest.raises(recal.BadInputError, match="fx"):
        recal.Calibration(64, 48, -50, 50, 31.5, 23.5)
    with pytest.raises(recal.BadInputError, match="ROS frame name"):
        recal.Calibration(64, 48, 50, 50, 31.5, 23.5, child_frame="my camera")
    with pytest.raises(recal.BadInputError, match="T_world_camera.*rigid"):
        recal.Calibration(64, 48, 50, 50, 31.5, 23.5, T_world_camera=np.diag([2.0, 1, 1, 1]))
    with pytest.raises(recal.BadInputError, match="NaN"):
        recal.Calibration.from_dict({"format": "recal-calibration/1", "depth_scale_m": float("nan")})
    with pytest.raises(recal.BadInputError, match="unknown field worksapce_world"):
        c = recal.Calibration(64, 48, 50, 50, 31.5, 23.5).to_dict()
        c["worksapce_world"] = {}
        recal.Calibration.from_dict(c)


def test_files_that_are_missing_or_malformed(tmp_path):
    with pytest.raises(recal.BadInputError, match="does not exist"):
        recal.Recording(str(tmp_path / "nothing"))
    (tmp_path / "cloud.ply").write_text("ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nend_header\n1\n")
    with pytest.raises(recal.BadInputError, match="cloud.ply"):
        recal.read_point_cloud(str(tmp_path / "cloud.ply"))
    with pytest.raises(recal.BadInputError, match="'earthquake' is not a scenario"):
        recal.simulate("earthquake")


def test_a_write_that_fails_is_a_runtime_failure(tmp_path, small):
    calibration, _ = small
    (tmp_path / "dir.json").mkdir()
    with pytest.raises(recal.RuntimeFailure) as caught:
        calibration.save(str(tmp_path / "dir.json"))
    assert isinstance(caught.value, RuntimeError) and caught.value.kind == "runtime"
