"""The Python package `recal`: `pip install --no-build-isolation .` builds the module with CMake
(python/CMakeLists.txt, the whole library, Release) for the interpreter that runs pip, and packs it with the
package's Python files and type stubs.

Debian's pip installs into a virtual environment that sees Debian's numpy (docs/USER_GUIDE.md, "Python"):
    /usr/bin/python3 -m venv --system-site-packages .venv
    .venv/bin/pip install --no-build-isolation .
Environment: RECAL_CMAKE_BUILD_DIR, the CMake build tree to use (default build/python-package; an existing one,
e.g. build, is reused as it is configured); RECAL_JOBS, build parallelism (default: all cores); CMAKE_ARGS, more
-D options for a new build tree.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent


class CMakeModule(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class BuildWithCMake(build_ext):
    def build_extension(self, extension):
        build_dir = Path(os.environ.get("RECAL_CMAKE_BUILD_DIR") or ROOT / "build" / "python-package")
        # The interpreter itself, not a virtual environment's link to it: a build tree keeps it (its tests run it),
        # and a venv may be deleted after the install.
        interpreter = os.path.realpath(getattr(sys, "_base_executable", None) or sys.executable)
        configure = ["cmake", "-S", str(ROOT), "-B", str(build_dir), "-DRECAL_BUILD_PYTHON=ON"]
        cache = build_dir / "CMakeCache.txt"
        if cache.exists():
            # An existing tree keeps its interpreter; it must be the one that runs pip (the module's ABI).
            configured = next((line.split("=", 1)[1].strip() for line in cache.read_text().splitlines()
                               if line.startswith("Python3_EXECUTABLE:")), None)
            if configured and os.path.realpath(configured) != interpreter:
                raise RuntimeError(f"{build_dir} is configured for {configured}, pip runs {interpreter}: use "
                                   "another RECAL_CMAKE_BUILD_DIR")
        else:
            configure += [f"-DPython3_EXECUTABLE={interpreter}", "-DCMAKE_BUILD_TYPE=Release",
                          "-DRECAL_BUILD_TESTS=OFF", "-DRECAL_BUILD_BENCH=OFF"]
            configure += os.environ.get("CMAKE_ARGS", "").split()
        subprocess.run(configure, check=True)
        jobs = os.environ.get("RECAL_JOBS") or str(os.cpu_count() or 1)
        subprocess.run(["cmake", "--build", str(build_dir), "--target", "recal_python", "-j", jobs], check=True)
        built = sorted((build_dir / "python" / "recal").glob("_recal*.so"))
        if len(built) != 1:
            raise RuntimeError(f"expected one built module in {build_dir / 'python' / 'recal'}, found {built}")
        destination = Path(self.get_ext_fullpath(extension.name))
        destination.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(built[0], destination)


setup(
    name="recal",
    version="0.1.0",
    description="Markerless extrinsic recalibration of depth + IR cameras, with a verdict",
    packages=["recal"],
    package_dir={"": "python"},
    package_data={"recal": ["__init__.pyi", "py.typed"]},
    ext_modules=[CMakeModule("recal._recal")],
    cmdclass={"build_ext": BuildWithCMake},
    # setuptools' own staging stays out of CMake's build trees.
    options={"build": {"build_base": str(Path("build") / "python-setuptools")}},
    python_requires=">=3.8",
    install_requires=["numpy"],
    zip_safe=False,
)
