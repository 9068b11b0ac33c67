"""Builds the extension torsomorph._core with this repository's CMake for pip.

The build folder is $TORSOMORPH_BUILD_DIR when set, else build/ when scripts/setup has
configured it (the extension is then rebuilt there, usually in seconds), else build/pip,
configured here for the running Python. The package's __init__.py, type stubs and py.typed
come from python/torsomorph.
"""

import os
import pathlib
import shutil
import subprocess
import sys
import sysconfig

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent


def build_folder():
    given = os.environ.get("TORSOMORPH_BUILD_DIR")
    if given:
        return pathlib.Path(given).resolve()
    if (ROOT / "build" / "CMakeCache.txt").is_file():
        return ROOT / "build"
    return ROOT / "build" / "pip"


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        folder = build_folder()
        if not (folder / "CMakeCache.txt").is_file():
            folder.mkdir(parents=True, exist_ok=True)
            subprocess.run(["cmake", "-S", str(ROOT), "-B", str(folder), "-DCMAKE_BUILD_TYPE=Release",
                            "-DTORSOMORPH_PYTHON=ON", "-DPYTHON_EXECUTABLE=" + sys.executable], check=True)
        jobs = str(os.cpu_count() or 1)
        subprocess.run(["cmake", "--build", str(folder), "--target", "torsomorph_python", "--parallel", jobs], check=True)
        built = folder / "python" / "torsomorph" / ("_core" + sysconfig.get_config_var("EXT_SUFFIX"))
        if not built.is_file():
            raise RuntimeError(f"{built} was not built: pybind11-dev and python3-dev missing, or {folder} is configured "
                               f"for another Python than {sys.executable} (set TORSOMORPH_BUILD_DIR to a new folder)")
        target = pathlib.Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(built, target)


setup(
    options={"build": {"build_base": str(build_folder() / "setuptools")}},  # not setuptools' build/ in the source
    packages=["torsomorph"],
    package_dir={"torsomorph": "python/torsomorph"},
    package_data={"torsomorph": ["__init__.pyi", "py.typed"]},
    ext_modules=[Extension("torsomorph._core", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    zip_safe=False,
)
