"""Shared fixtures of the Python tests: the real datasets, the CLI, one simulated cell per session.

ctest runs each test file with PYTHONPATH=<build>/python, RECAL_CLI (the recal executable) and
RECAL_SHARED_DATA_DEFAULT set (python/CMakeLists.txt). By hand: PYTHONPATH=build/python /usr/bin/python3 -m pytest
tests/python. Real data is RECAL_SHARED_DATA, else ../shared/data next to the checkout; a missing dataset skips the
test, and with CI=true fails it, as in the C++ suites.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPOSITORY = Path(__file__).resolve().parents[2]

try:
    import recal  # noqa: F401
except ImportError:  # run by hand without PYTHONPATH: the default build tree
    sys.path.insert(0, str(REPOSITORY / "build" / "python"))
    import recal  # noqa: F401


def shared_data(relative):
    """The path of a shared dataset; skips the test without it (fails it when CI=true)."""
    root = os.environ.get("RECAL_SHARED_DATA") or os.environ.get("RECAL_SHARED_DATA_DEFAULT") or str(
        REPOSITORY.parent / "shared" / "data")
    path = Path(root) / relative
    if not path.exists():
        message = f"shared dataset {path} not found (RECAL_SHARED_DATA)"
        if os.environ.get("CI") == "true":
            pytest.fail(message + " and CI=true")
        pytest.skip(message)
    return path


def cli_path():
    if "RECAL_CLI" in os.environ:
        return Path(os.environ["RECAL_CLI"])
    return Path(recal.__file__).resolve().parents[2] / "apps" / "recal" / "recal"


def run_cli(*arguments, check=None):
    """Runs `recal ARGUMENTS`; returns the CompletedProcess (text). check: the exit code required."""
    result = subprocess.run([str(cli_path()), *map(str, arguments)], capture_output=True, text=True, timeout=300)
    if check is not None:
        assert result.returncode == check, result.stderr + result.stdout
    return result


def run_cli_json(*arguments, check=0):
    return json.loads(run_cli(*arguments, check=check).stdout)


def pose_distance(A, B):
    """Translation [m] and rotation [deg] between two 4x4 poses."""
    D = np.linalg.inv(A) @ B
    angle = np.degrees(np.arccos(np.clip((np.trace(D[:3, :3]) - 1) / 2, -1.0, 1.0)))
    return float(np.linalg.norm(D[:3, 3])), float(angle)


def rigid(axis, angle_deg, translation):
    """A 4x4 pose: rotation about `axis` by angle_deg, then `translation` [m]."""
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    a = np.radians(angle_deg)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    T = np.eye(4)
    T[:3, :3] = np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K
    T[:3, 3] = translation
    return T


def transformed(points, T):
    return np.asarray(points, float) @ T[:3, :3].T + T[:3, 3]


@pytest.fixture(scope="session")
def bumped_cell(tmp_path_factory):
    """A simulated 10 cm camera bump (the CLI tests' cell), in memory and on disk: (scenario, directory)."""
    directory = tmp_path_factory.mktemp("cell") / "cell"
    scenario = recal.simulate("camera-bump", "x10", seed=5, out=str(directory))
    return scenario, directory
