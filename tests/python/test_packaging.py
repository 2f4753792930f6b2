"""`pip wheel --no-build-isolation .` (what `pip install --no-build-isolation .` builds): setup.py drives CMake,
and the wheel holds the module, its Python files and the type stubs, and imports on its own. The test reuses the
build tree the suite runs from (RECAL_CMAKE_BUILD_DIR), where the module is already built."""

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import recal
from conftest import REPOSITORY


def test_pip_builds_a_wheel_that_imports_on_its_own(tmp_path):
    build_tree = Path(recal.__file__).resolve().parents[2]  # <build>/python/recal/__init__.py
    environment = dict(os.environ, RECAL_CMAKE_BUILD_DIR=str(build_tree), RECAL_JOBS="1")
    environment.pop("PYTHONPATH", None)
    built = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-build-isolation", "--no-deps",
                            "--no-cache-dir", "-w", str(tmp_path / "wheels"), str(REPOSITORY)],
                           capture_output=True, text=True, env=environment, timeout=600)
    assert built.returncode == 0, built.stdout + built.stderr
    wheel = next((tmp_path / "wheels").glob("recal-*.whl"))
    with zipfile.ZipFile(wheel) as archive:
        names = set(archive.namelist())
        assert {"recal/__init__.py", "recal/__init__.pyi", "recal/py.typed"} <= names
        assert any(n.startswith("recal/_recal") and n.endswith(".so") for n in names)
        archive.extractall(tmp_path / "site")
    check = ("import numpy, recal; assert recal.__file__.startswith(%r); "
             "p = numpy.random.default_rng(0).uniform(-1, 1, (500, 3)); "
             "print(recal.register(p + 0.01, p, 'icp').status)" % str(tmp_path / "site"))
    imported = subprocess.run([sys.executable, "-c", check], capture_output=True, text=True,
                              env=dict(environment, PYTHONPATH=str(tmp_path / "site")), cwd=tmp_path, timeout=60)
    assert imported.returncode == 0, imported.stderr
    assert imported.stdout.strip() == "converged"
