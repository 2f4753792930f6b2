"""The install the user guide documents: a virtual environment over Debian's packages, then
`pip install --no-build-isolation .`, where setup.py drives CMake. The environment gets the module, its Python
files and the type stubs, and imports them on its own. The test reuses the build tree the suite runs from
(RECAL_CMAKE_BUILD_DIR), where the module is already built, and keeps pip off the network (PIP_NO_INDEX)."""

import os
import subprocess
import sys
from pathlib import Path

import recal
from conftest import REPOSITORY


def test_pip_installs_the_package_into_a_virtual_environment(tmp_path):
    build_tree = Path(recal.__file__).resolve().parents[2]  # <build>/python/recal/__init__.py
    cache = build_tree / "CMakeCache.txt"
    interpreter_before = [line for line in cache.read_text().splitlines() if line.startswith("Python3_EXECUTABLE:")]
    environment = dict(os.environ, RECAL_CMAKE_BUILD_DIR=str(build_tree), RECAL_JOBS="1", PIP_NO_INDEX="1",
                       PIP_DISABLE_PIP_VERSION_CHECK="1")
    environment.pop("PYTHONPATH", None)
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv)], check=True, timeout=120)
    installed = subprocess.run([str(venv / "bin" / "pip"), "install", "--no-build-isolation", "--no-cache-dir",
                                str(REPOSITORY)], capture_output=True, text=True, env=environment, timeout=600)
    assert installed.returncode == 0, installed.stdout + installed.stderr
    # The build tree keeps its interpreter (the suite runs it), not the venv's that goes away with tmp_path.
    assert [line for line in cache.read_text().splitlines()
            if line.startswith("Python3_EXECUTABLE:")] == interpreter_before
    package = next((venv / "lib").glob("python3*/site-packages/recal"))
    names = {p.name for p in package.iterdir()}
    assert {"__init__.py", "__init__.pyi", "py.typed"} <= names
    assert any(n.startswith("_recal") and n.endswith(".so") for n in names)
    check = ("import numpy, recal; assert recal.__file__.startswith(%r), recal.__file__; "
             "p = numpy.random.default_rng(0).uniform(-1, 1, (500, 3)); "
             "print(recal.register(p + 0.01, p, 'icp').status)" % str(package))
    imported = subprocess.run([str(venv / "bin" / "python"), "-c", check], capture_output=True, text=True,
                              env=environment, cwd=tmp_path, timeout=60)
    assert imported.returncode == 0, imported.stderr
    assert imported.stdout.strip() == "converged"
