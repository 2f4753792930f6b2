"""recal against Open3D's Python module on the same clouds: point-to-point and point-to-plane ICP minimise the
same cost (nearest neighbours within the same gate, the same target normals), so both must stop at the same
pose, within the two methods' combined tolerance.

Each method's tolerance is how far from the optimum its stopping rule lets it end: recal stops once an update
moves the data less than 1e-7 m and 1e-5 deg, and its coordinates are float32 (7e-8 relative: 2e-7 m at 3 m);
Open3D stops once fitness and inlier RMSE change by less than 1e-10 relative. Both are set well inside 1e-6 m and
1e-4 deg of the optimum, so the two poses must agree within 2e-6 m and 2e-4 deg. Timing beside Open3D is
bench/python/open3d_comparison.py, not a test."""

import numpy as np
import pytest

import recal
from conftest import pose_distance, rigid, run_cli, shared_data, transformed

o3d = pytest.importorskip("open3d")
registration = o3d.pipelines.registration

TOLERANCE_M = 1e-6  # each method's, see the module's docstring
TOLERANCE_DEG = 1e-4


def open3d_cloud(points, normals=None):
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.asarray(points, dtype=np.float64)))
    if normals is not None:
        cloud.normals = o3d.utility.Vector3dVector(np.asarray(normals, dtype=np.float64))
    return cloud


def target_normals(points):
    """Open3D's normals of the target (20 neighbours, towards the origin), given to both methods."""
    cloud = open3d_cloud(points)
    cloud.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(20))
    cloud.orient_normals_towards_camera_location(np.zeros(3))
    return np.asarray(cloud.normals)


def both(source, target, method, gate):
    normals = target_normals(target) if method == "nicp" else None
    ours = recal.register(source, target, method, max_correspondence_distance=gate, target_normals=normals,
                          max_iterations=100, translation_epsilon=1e-7, rotation_epsilon_deg=1e-5)
    estimation = (registration.TransformationEstimationPointToPlane() if method == "nicp"
                  else registration.TransformationEstimationPointToPoint())
    theirs = registration.registration_icp(open3d_cloud(source), open3d_cloud(target, normals), gate, np.eye(4),
                                           estimation, registration.ICPConvergenceCriteria(1e-10, 1e-10, 100))
    return ours, theirs


def expect_same_optimum(ours, theirs):
    assert ours.converged, ours
    translation_m, rotation_deg = pose_distance(ours.T_target_source, theirs.transformation)
    assert translation_m < 2 * TOLERANCE_M and rotation_deg < 2 * TOLERANCE_DEG, (translation_m, rotation_deg)
    # The same pairs at the same pose: the same fitness, and the same RMS distance of the inliers.
    assert ours.fitness == pytest.approx(theirs.fitness, abs=1e-3)
    assert ours.inlier_rmse == pytest.approx(theirs.inlier_rmse, rel=1e-4, abs=1e-7)


@pytest.mark.parametrize("method", ["icp", "nicp"])
def test_a_known_motion_of_the_bunny(method):
    target = recal.read_point_cloud(str(shared_data("pcl_bunny/bun0.pcd"))).points
    T_true = rigid([0.3, 1, 0], 10, [0.01, 0.02, -0.005])
    source = transformed(target, np.linalg.inv(T_true))
    ours, theirs = both(source, target, method, 0.05)
    expect_same_optimum(ours, theirs)
    for T in (ours.T_target_source, theirs.transformation):
        translation_m, rotation_deg = pose_distance(T, T_true)
        assert translation_m < 2e-5 and rotation_deg < 2e-3


@pytest.mark.parametrize("method", ["icp", "nicp"])
def test_two_real_scans_of_the_bunny(method):
    # bun0 and bun4 see the bunny from two sides; PCL gives their motion to 6 digits (pcl_bunny/SOURCE.md).
    source = recal.read_point_cloud(str(shared_data("pcl_bunny/bun0.pcd"))).points
    target = recal.read_point_cloud(str(shared_data("pcl_bunny/bun4.pcd"))).points
    T_pcl = np.array([[0.825336, 0, -0.564642, 0.037267], [0, 1, 0, 0], [0.564642, 0, 0.825336, 0.038325],
                      [0, 0, 0, 1]])
    ours, theirs = both(source, target, method, 0.02)
    expect_same_optimum(ours, theirs)
    translation_m, rotation_deg = pose_distance(ours.T_target_source, T_pcl)
    assert translation_m < 0.01 and rotation_deg < 5


def test_two_real_depth_frames(tmp_path):
    # TUM fr1/xyz, two frames of a Kinect v1 moving by about a centimetre, through recal's importer and reader.
    recording = tmp_path / "tum"
    run_cli("convert", shared_data("tum_fr1_xyz_dvo_pairs/case_1"), recording, check=0)
    frames = recal.Recording(str(recording))
    calibration = frames.calibration
    clouds = []
    for index in frames.frame_indices:
        organized = recal.backproject(frames.read_frame(index).depth, calibration)
        clouds.append(organized[np.isfinite(organized[..., 2])][::8])
    ours, theirs = both(clouds[1], clouds[0], "nicp", 0.05)
    expect_same_optimum(ours, theirs)
    # The dataset's motion capture, rounded to 0.1 mm and 0.01 deg, is not the depth's optimum: both are a few mm off.
    truth = np.linalg.inv(frames.ground_truth[0]) @ frames.ground_truth[1]
    translation_m, rotation_deg = pose_distance(ours.T_target_source, truth)
    assert translation_m < 0.01 and rotation_deg < 0.5
