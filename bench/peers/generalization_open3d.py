#!/usr/bin/python3
"""Open3D beside recal on every family of `recal experiment generalization`: the same cases, exported with
`--export-cases DIR`, registered by Open3D's point-to-plane ICP from the identity (4, 2, 1 cm voxels) and by Open3D's
FPFH + RANSAC global registration followed by the same ICP, each judged as the experiment judges recal (within the
family's tolerance of the truth: 5 mm / 0.25 deg; unmoved cells 0.3 mm; 7-Scenes pairs 15 mm / 0.75 deg).

Open3D has no verdict: it returns a pose for every case, so its "accepted and wrong" is every pose outside the
tolerance, and a degenerate cell cannot be refused. The column "fitness >= 0.9" is the gate an integrator would
write (Open3D's inlier fraction at the finest scale) and how many of the poses it lets through are wrong.

    build/apps/recal/recal experiment generalization --out OUT --threads 2 --export-cases CASES
    /usr/bin/python3 bench/peers/generalization_open3d.py CASES --recal OUT/generalization/generalization.csv \\
        --csv open3d.csv --out OUT/generalization/peers.md

PCL's rows come from recal-generalization-pcl (bench/peers/generalization_pcl.cpp) in the same CSV schema; --from-csv
with both files renders one table (a later file's row replaces an earlier one of the same family, case and method):

    /usr/bin/python3 bench/peers/generalization_open3d.py --from-csv open3d.csv pcl.csv \\
        --recal OUT/generalization/generalization.csv --csv peers.csv --out peers.md

One thread (OMP_NUM_THREADS=1 is set before Open3D loads), as recal's figures are.
"""
import argparse
import csv
import json
import os
import sys
import time
from collections import OrderedDict
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
import numpy as np  # noqa: E402
import open3d as o3d  # noqa: E402

ICP_VOXELS_M = (0.04, 0.02, 0.01)
GLOBAL_VOXEL_M = 0.05
FITNESS_GATE = 0.9


def with_normals(cloud, voxel):
    down = cloud.voxel_down_sample(voxel)
    down.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=3 * voxel, max_nn=30))
    return down


def multi_scale_icp(current, reference, start, voxels=ICP_VOXELS_M):
    T, fitness = start, 0.0
    for voxel in voxels:
        a, b = with_normals(current, voxel), with_normals(reference, voxel)
        r = o3d.pipelines.registration.registration_icp(
            a, b, 2.5 * voxel, T, o3d.pipelines.registration.TransformationEstimationPointToPlane(),
            o3d.pipelines.registration.ICPConvergenceCriteria(1e-7, 1e-7, 60))
        T, fitness = r.transformation, r.fitness
    return T, fitness


def global_then_icp(current, reference, seed):
    voxel = GLOBAL_VOXEL_M
    a, b = with_normals(current, voxel), with_normals(reference, voxel)
    search = o3d.geometry.KDTreeSearchParamHybrid(radius=5 * voxel, max_nn=100)
    fa = o3d.pipelines.registration.compute_fpfh_feature(a, search)
    fb = o3d.pipelines.registration.compute_fpfh_feature(b, search)
    o3d.utility.random.seed(seed)
    coarse = o3d.pipelines.registration.registration_ransac_based_on_feature_matching(
        a, b, fa, fb, True, 1.5 * voxel,
        o3d.pipelines.registration.TransformationEstimationPointToPoint(False), 3,
        [o3d.pipelines.registration.CorrespondenceCheckerBasedOnEdgeLength(0.9),
         o3d.pipelines.registration.CorrespondenceCheckerBasedOnDistance(1.5 * voxel)],
        o3d.pipelines.registration.RANSACConvergenceCriteria(100000, 0.999))
    return multi_scale_icp(current, reference, coarse.transformation, voxels=(0.02, 0.01))


def errors(T, truth):
    error = np.linalg.inv(truth) @ T
    angle = np.degrees(np.arccos(np.clip((np.trace(error[:3, :3]) - 1) / 2, -1, 1)))
    return np.linalg.norm(T[:3, 3] - truth[:3, 3]), angle


def run_cases(cases_dir):
    rows = []
    dirs = sorted(d for d in Path(cases_dir).iterdir() if (d / "case.json").is_file())
    if not dirs:
        raise SystemExit(f"{cases_dir}: no exported cases (run the experiment with --export-cases {cases_dir})")
    for n, d in enumerate(dirs):
        case = json.loads((d / "case.json").read_text())
        truth = np.array(case["T_reference_current"], dtype=float).reshape(4, 4)
        reference = o3d.io.read_point_cloud(str(d / "reference.ply"))
        current = o3d.io.read_point_cloud(str(d / "current.ply"))
        methods = (("Open3D point-to-plane from the identity", lambda: multi_scale_icp(current, reference, np.eye(4))),
                   ("Open3D FPFH + RANSAC, then point-to-plane", lambda: global_then_icp(current, reference, n + 1)))
        for method, register in methods:
            start = time.process_time()
            T, fitness = register()
            ms = 1e3 * (time.process_time() - start)
            t, r = errors(T, truth)
            rows.append({"family": case["family"], "case": case["case"], "expected": case["expected"],
                         "method": method, "within": t <= case["max_translation_error_m"] and
                         r <= case["max_rotation_error_deg"], "fitness": fitness,
                         "translation_error_m": t, "rotation_error_deg": r, "ms": ms})
        print(f"\r{n + 1}/{len(dirs)} cases", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    return rows


def read_rows(paths):
    """The rows of every CSV in `paths`, in order; a row replaces an earlier one of the same family, case and
    method."""
    rows = OrderedDict()
    for path in paths:
        with open(path) as f:
            for row in csv.DictReader(f):
                row["within"] = row["within"] == "True"
                for key in ("fitness", "translation_error_m", "rotation_error_deg", "ms"):
                    row[key] = float(row[key])
                rows[(row["family"], row["case"], row["method"])] = row
    return list(rows.values())


def recal_success(path):
    """(family, 'keypoints'|'depth') -> (successes, runs) at the 5 mm / 0.25 deg tolerance."""
    out = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            if abs(float(row["tolerance_m"]) - 0.005) > 1e-9:
                continue
            s, n = out.get((row["family"], row["keypoints"]), (0, 0))
            out[(row["family"], row["keypoints"])] = (s + int(row["success"]), n + 1)
    return out


def percent(k, n):
    return f"{100.0 * k / n:.1f} % ({k}/{n})" if n else "-"


def by_family(rows):
    """family -> method -> rows, both in the order they first appear."""
    families = OrderedDict()
    for row in rows:
        families.setdefault(row["family"], OrderedDict()).setdefault(row["method"], []).append(row)
    return families


def recal_columns(recal, family):
    if not recal:
        return "-", "-"
    return percent(*recal.get((family, "keypoints"), (0, 0))), percent(*recal.get((family, "depth"), (0, 0)))


def within_text(m):
    if m[0]["expected"] == "refused as degenerate":
        return "cannot refuse"
    return percent(sum(r["within"] for r in m), len(m))


def summary(families, recal):
    """One row per family: recal's success and every peer method's share within tolerance."""
    methods = list(OrderedDict((m, None) for f in families.values() for m in f))
    lines = ["| family | cases | recal with IR | recal depth only | " + " | ".join(methods) + " |",
             "|---|---|---|---|" + "---|" * len(methods)]
    for family, family_methods in families.items():
        cases = max(len(m) for m in family_methods.values())
        cells = [within_text(family_methods[m]) if m in family_methods else "-" for m in methods]
        lines.append(f"| {family} | {cases} | {' | '.join(recal_columns(recal, family))} | {' | '.join(cells)} |")
    return lines


def details(families, recal):
    """One row per family and peer method: within tolerance, the fitness gate and the CPU time."""
    lines = ["| family | cases | recal with IR | recal depth only | peer method | within tolerance | "
             f"fitness >= {FITNESS_GATE}: accepted / of them wrong | median CPU time [ms] |",
             "|---|---|---|---|---|---|---|---|"]
    for family, family_methods in families.items():
        ir, depth = recal_columns(recal, family)
        for method, m in family_methods.items():
            degenerate = m[0]["expected"] == "refused as degenerate"
            gated = [r for r in m if r["fitness"] >= FITNESS_GATE]
            wrong = len(gated) if degenerate else sum(not r["within"] for r in gated)
            lines.append(f"| {family} | {len(m)} | {ir} | {depth} | {method} | {within_text(m)} | "
                         f"{len(gated)} / {wrong} | {np.median([r['ms'] for r in m]):.0f} |")
    return lines


def report(rows, recal):
    families = by_family(rows)
    return "\n".join(summary(families, recal) + [""] + details(families, recal)) + "\n"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("cases", nargs="?", help="the directory given to --export-cases")
    parser.add_argument("--recal", help="the experiment's generalization.csv, for recal's columns")
    parser.add_argument("--out", help="write the markdown table here (also printed)")
    parser.add_argument("--csv", help="write one row per case and method here")
    parser.add_argument("--from-csv", nargs="+", metavar="CSV",
                        help="do not register: read the rows earlier runs wrote (this script's --csv, "
                             "recal-generalization-pcl's --csv), e.g. the table again beside a newer recal run")
    args = parser.parse_args()
    if not args.from_csv and not args.cases:
        parser.error("the cases directory (or --from-csv) is needed")
    rows = read_rows(args.from_csv) if args.from_csv else run_cases(args.cases)
    table = report(rows, recal_success(args.recal) if args.recal else None)
    print(table)
    if args.out:
        Path(args.out).write_text(table)
    if args.csv:
        with open(args.csv, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)


if __name__ == "__main__":
    main()
