"""`pip install --no-build-isolation .` works offline with the build tools present: the
installed package imports from where pip put it and fits a case."""

import importlib.util
import os
import pathlib
import re
import subprocess
import sys

import pytest

import torsomorph

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.mark.skipif(any(importlib.util.find_spec(m) is None for m in ("pip", "setuptools", "wheel")),
                    reason="pip, setuptools or wheel is not installed (Debian: python3-pip)")
def test_pip_installs_the_package_offline(tmp_path):
    target = tmp_path / "site"
    env = os.environ.copy()
    env.pop("PYTHONPATH", None)
    env["PIP_NO_INDEX"] = "1"  # nothing from a package index: the build tools must be there
    # The suite's build folder (the extension is up to date there: pip only copies it).
    env.setdefault("TORSOMORPH_BUILD_DIR", str(pathlib.Path(torsomorph.__file__).resolve().parents[2]))
    r = subprocess.run([sys.executable, "-m", "pip", "install", "--no-build-isolation", "--no-deps", "--quiet", "--target", str(target),
                        str(ROOT)], capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    package = target / "torsomorph"
    assert (package / "__init__.pyi").is_file() and (package / "py.typed").is_file()
    assert list(package.glob("_core*.so"))
    env["PYTHONPATH"] = str(target)
    code = ("import torsomorph, pathlib, sys\n"
            "assert pathlib.Path(torsomorph.__file__).parent == pathlib.Path(sys.argv[1]), torsomorph.__file__\n"
            "r = torsomorph.fit(torsomorph.read_case(sys.argv[2]), resolution='coarse', soft_tissue=False)\n"
            "assert r.converged and r.metrics['MT_Cobb_deg'] > 10.0\n")
    subprocess.run([sys.executable, "-c", code, str(package), str(ROOT / "examples" / "rt_ll.json")], check=True, env=env, cwd=tmp_path)


def test_the_package_version_is_the_projects():
    pyproject = (ROOT / "pyproject.toml").read_text()
    cmake = (ROOT / "CMakeLists.txt").read_text()
    assert re.search(r'^version = "([^"]+)"', pyproject, re.M).group(1) == torsomorph.__version__
    assert re.search(r"project\(torsomorph VERSION ([0-9.]+)", cmake).group(1) == torsomorph.__version__
