#!/usr/bin/python3
"""Open3D's multi-scale point-to-plane ICP (4, 2, 1 cm voxels, from the identity) on the 7-Scenes pairs that
`recal experiment generalization` judges against the dataset's own truth (frame 150 -> 155..170), printing how far
Open3D's pose lies from that truth. Where recal and Open3D both end a centimetre or more from the truth, it is the
truth (KinectFusion tracking, approximate intrinsics 585/320/240) that is off, not one method.

    /usr/bin/python3 bench/peers/seven_scenes_pairs_open3d.py [--data ../shared/data]
"""
import argparse
from pathlib import Path

import numpy as np
import open3d as o3d


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--data", default=str(Path(__file__).resolve().parents[3] / "shared" / "data"),
                        help="the shared data folder (default ../shared/data)")
    parser.add_argument("--frames", default="155,159,163,166,170", help="current frames, reference is 150")
    args = parser.parse_args()
    frames = Path(args.data) / "7scenes_tsdf_fusion_sample" / "rgbd-frames"
    if not frames.is_dir():
        raise SystemExit(f"{frames}: not found (set --data to the shared data folder)")
    lens = o3d.camera.PinholeCameraIntrinsic(640, 480, 585, 585, 320, 240)

    def cloud(i):
        depth = o3d.io.read_image(str(frames / f"frame-{i:06d}.depth.png"))
        return o3d.geometry.PointCloud.create_from_depth_image(depth, lens, depth_scale=1000.0, depth_trunc=4.0)

    def camera_to_world(i):
        return np.loadtxt(frames / f"frame-{i:06d}.pose.txt")

    reference = cloud(150)
    print("pair, true motion [mm], Open3D's distance from the truth: translation [mm] / rotation [deg], fitness")
    for j in (int(f) for f in args.frames.split(",")):
        current = cloud(j)
        T = np.eye(4)
        for voxel in (0.04, 0.02, 0.01):
            a, b = current.voxel_down_sample(voxel), reference.voxel_down_sample(voxel)
            for p in (a, b):
                p.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=3 * voxel, max_nn=30))
            r = o3d.pipelines.registration.registration_icp(
                a, b, 2.5 * voxel, T, o3d.pipelines.registration.TransformationEstimationPointToPlane(),
                o3d.pipelines.registration.ICPConvergenceCriteria(1e-7, 1e-7, 60))
            T = r.transformation
        truth = np.linalg.inv(camera_to_world(150)) @ camera_to_world(j)  # T_reference_current
        error = np.linalg.inv(truth) @ T
        angle = np.degrees(np.arccos(np.clip((np.trace(error[:3, :3]) - 1) / 2, -1, 1)))
        print(f"150 -> {j}, {1e3 * np.linalg.norm(truth[:3, 3]):.1f}, "
              f"{1e3 * np.linalg.norm(T[:3, 3] - truth[:3, 3]):.1f} / {angle:.3f}, {r.fitness:.3f}")


if __name__ == "__main__":
    main()
