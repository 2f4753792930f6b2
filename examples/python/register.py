"""Registers one point cloud file onto another and prints the pose with what the data pins down.

    python3 register.py SOURCE.ply TARGET.pcd [--method nicp] [--max-distance 0.05]
"""
import argparse

import numpy as np

import recal

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("source")
parser.add_argument("target")
parser.add_argument("--method", default="nicp", choices=["icp", "nicp", "gicp", "ndt", "symmetric"])
parser.add_argument("--max-distance", type=float, default=0.05, help="correspondence gate [m]")
args = parser.parse_args()

source = recal.read_point_cloud(args.source)
target = recal.read_point_cloud(args.target)
result = recal.register(source.points, target.points, method=args.method,
                        max_correspondence_distance=args.max_distance, target_normals=target.normals)

np.set_printoptions(precision=6, suppress=True)
print(f"{result.status} after {result.iterations} iterations in {result.time_ms:.1f} ms")
print("T_target_source =\n", result.T_target_source)
print(f"fitness {result.fitness:.3f}, inlier RMSE {1000 * result.inlier_rmse:.2f} mm")
sigma = np.sqrt(np.clip(np.diag(result.covariance), 0, None))
print(f"1 sigma: rotation {np.degrees(sigma[:3])} deg, translation {1000 * sigma[3:]} mm")
for direction in result.degenerate_directions:
    print("not pinned down:", direction.description)
raise SystemExit(0 if result.converged else 1)
