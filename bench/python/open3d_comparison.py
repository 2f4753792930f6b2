"""recal's Python module beside Open3D's on the same clouds: time, and the poses against each other and the truth.

Both run point-to-point (icp) or point-to-plane (nicp) ICP from the identity with the same gate and the same target
normals (Open3D's, 20 neighbours); recal's convergence epsilons 1e-7 m / 1e-5 deg, Open3D's relative fitness and
RMSE 1e-10, at most 100 iterations each. Times are the median of --repetitions calls (normals not included). Open3D
runs OpenMP's thread count: set OMP_NUM_THREADS=1 for one thread, as recal's --threads 1 (the default).

    OMP_NUM_THREADS=1 PYTHONPATH=build/python /usr/bin/python3 bench/python/open3d_comparison.py \
        --csv bench/results/python_open3d.csv

Needs the shared data (RECAL_SHARED_DATA or ../shared/data) and the recal executable (--cli) for the TUM import.
Never part of the test suite (tests/python/test_open3d.py checks the poses).
"""

import argparse
import csv
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import open3d as o3d

import recal

REPOSITORY = Path(__file__).resolve().parents[2]
registration = o3d.pipelines.registration


def pose_distance(A, B):
    D = np.linalg.inv(A) @ B
    return float(np.linalg.norm(D[:3, 3])), float(np.degrees(np.arccos(np.clip((np.trace(D[:3, :3]) - 1) / 2, -1, 1))))


def rigid(axis, angle_deg, translation):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    a = np.radians(angle_deg)
    T = np.eye(4)
    T[:3, :3] = np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K
    T[:3, 3] = translation
    return T


def open3d_cloud(points, normals=None):
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.asarray(points, dtype=np.float64)))
    if normals is not None:
        cloud.normals = o3d.utility.Vector3dVector(normals)
    return cloud


def normals_of(points):
    cloud = open3d_cloud(points)
    cloud.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(20))
    cloud.orient_normals_towards_camera_location(np.zeros(3))
    return np.asarray(cloud.normals)


def cases(data, cli, scratch):
    """(name, source, target, gate [m], truth or None) per case."""
    bun0 = recal.read_point_cloud(str(data / "pcl_bunny/bun0.pcd")).points.astype(np.float64)
    bun4 = recal.read_point_cloud(str(data / "pcl_bunny/bun4.pcd")).points.astype(np.float64)
    T = rigid([0.3, 1, 0], 10, [0.01, 0.02, -0.005])
    yield "bunny_known_motion", (bun0 - T[:3, 3]) @ T[:3, :3], bun0, 0.05, T
    T_pcl = np.array([[0.825336, 0, -0.564642, 0.037267], [0, 1, 0, 0], [0.564642, 0, 0.825336, 0.038325],
                      [0, 0, 0, 1]])
    yield "bun0_bun4", bun0, bun4, 0.02, T_pcl
    tum = scratch / "tum"
    subprocess.run([str(cli), "convert", str(data / "tum_fr1_xyz_dvo_pairs/case_1"), str(tum)], check=True,
                   capture_output=True)
    frames = recal.Recording(str(tum))
    clouds = []
    for index in frames.frame_indices:
        organized = recal.backproject(frames.read_frame(index).depth, frames.calibration)
        clouds.append(organized[np.isfinite(organized[..., 2])].astype(np.float64))
    truth = np.linalg.inv(frames.ground_truth[0]) @ frames.ground_truth[1]
    yield "tum_pair_every_4th", clouds[1][::4], clouds[0][::4], 0.05, truth
    yield "tum_pair_full", clouds[1], clouds[0], 0.05, truth
    cell = recal.simulate("camera-bump", "tx=0.01,rz_deg=1", seed=3)
    clouds = []
    for r in (cell.reference, cell.current):
        organized = recal.backproject(r.frames[0].depth, r.calibration)
        clouds.append(organized[np.isfinite(organized[..., 2])].astype(np.float64))
    yield "kinect2_cell_full", clouds[1], clouds[0], 0.05, cell.T_reference_current


def median_time(call, repetitions):
    times, result = [], None
    for _ in range(repetitions):
        start = time.perf_counter()
        result = call()
        times.append(1e3 * (time.perf_counter() - start))
    return statistics.median(times), result


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repetitions", type=int, default=5)
    parser.add_argument("--threads", type=int, default=1, help="recal's num_threads")
    parser.add_argument("--csv", help="write the rows here")
    parser.add_argument("--cli", default=str(REPOSITORY / "build" / "apps" / "recal" / "recal"))
    args = parser.parse_args()
    data = Path(os.environ.get("RECAL_SHARED_DATA") or REPOSITORY.parent / "shared" / "data")
    print(f"# {platform.processor() or platform.machine()}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}, "
          f"OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS', 'unset')}, recal threads {args.threads}, "
          f"open3d {o3d.__version__}, numpy {np.__version__}, python {sys.version.split()[0]}")
    rows = []
    with tempfile.TemporaryDirectory() as scratch:
        for name, source, target, gate, truth in cases(data, args.cli, Path(scratch)):
            for method in ("icp", "nicp"):
                normals = normals_of(target) if method == "nicp" else None
                source_cloud, target_cloud = open3d_cloud(source), open3d_cloud(target, normals)
                estimation = (registration.TransformationEstimationPointToPlane() if method == "nicp"
                              else registration.TransformationEstimationPointToPoint())
                ours_ms, ours = median_time(lambda: recal.register(
                    source, target, method, max_correspondence_distance=gate, target_normals=normals,
                    max_iterations=100, translation_epsilon=1e-7, rotation_epsilon_deg=1e-5,
                    num_threads=args.threads), args.repetitions)
                theirs_ms, theirs = median_time(lambda: registration.registration_icp(
                    source_cloud, target_cloud, gate, np.eye(4), estimation,
                    registration.ICPConvergenceCriteria(1e-10, 1e-10, 100)), args.repetitions)
                between = pose_distance(ours.T_target_source, theirs.transformation)
                ours_error = pose_distance(ours.T_target_source, truth)
                theirs_error = pose_distance(theirs.transformation, truth)
                rows.append({
                    "case": name, "method": method, "source_points": len(source), "target_points": len(target),
                    "recal_ms": round(ours_ms, 2), "open3d_ms": round(theirs_ms, 2),
                    "recal_status": ours.status, "recal_iterations": ours.iterations,
                    "recal_fitness": round(ours.fitness, 6), "open3d_fitness": round(theirs.fitness, 6),
                    "between_mm": between[0] * 1e3, "between_deg": between[1],
                    "recal_error_mm": ours_error[0] * 1e3, "recal_error_deg": ours_error[1],
                    "open3d_error_mm": theirs_error[0] * 1e3, "open3d_error_deg": theirs_error[1]})
                r = rows[-1]
                print(f"{name:20s} {method:5s} {len(source):7d} pts  recal {ours_ms:8.1f} ms  open3d {theirs_ms:8.1f} ms"
                      f"  apart {r['between_mm']:.2e} mm {r['between_deg']:.2e} deg  from truth recal "
                      f"{r['recal_error_mm']:.3f} mm / open3d {r['open3d_error_mm']:.3f} mm")
    if args.csv:
        with open(args.csv, "w", newline="") as out:
            writer = csv.DictWriter(out, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)


if __name__ == "__main__":
    main()
