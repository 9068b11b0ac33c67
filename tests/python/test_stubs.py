"""The type stubs describe the module as it is (mypy's stubtest), and every public function,
class, method and property has a docstring."""

import importlib.util
import inspect
import os
import pathlib
import subprocess
import sys

import pytest

import torsomorph

HERE = pathlib.Path(__file__).resolve().parent


@pytest.mark.skipif(importlib.util.find_spec("mypy") is None, reason="mypy is not installed (Debian: python3-mypy)")
def test_the_stubs_match_the_module():
    r = subprocess.run([sys.executable, "-m", "mypy.stubtest", "torsomorph", "--allowlist", str(HERE / "stubtest-allowlist.txt")],
                       capture_output=True, text=True, env=os.environ.copy())
    assert r.returncode == 0, r.stdout + r.stderr


def test_the_stubs_sit_beside_the_module():
    package = pathlib.Path(torsomorph.__file__).parent
    assert (package / "__init__.pyi").is_file() and (package / "py.typed").is_file()


def public(obj):
    return [n for n in dir(obj) if not n.startswith("_")]


def test_everything_public_has_a_docstring():
    missing = []
    for name in public(torsomorph):
        obj = getattr(torsomorph, name)
        if inspect.ismodule(obj):
            continue
        if not (obj.__doc__ or "").strip():
            missing.append(name)
        if inspect.isclass(obj) and not issubclass(obj, Exception):
            for member in public(obj):
                attr = inspect.getattr_static(obj, member)
                if not (getattr(attr, "__doc__", None) or "").strip():
                    missing.append(name + "." + member)
    assert not missing, missing


@pytest.mark.skipif(importlib.util.find_spec("mypy") is None, reason="mypy is not installed (Debian: python3-mypy)")
def test_the_examples_type_check_against_the_stubs_and_a_wrong_call_does_not(tmp_path):
    package_parent = str(pathlib.Path(torsomorph.__file__).resolve().parents[1])
    env = dict(os.environ, MYPYPATH=package_parent)

    def mypy(*paths):
        return subprocess.run([sys.executable, "-m", "mypy", "--ignore-missing-imports", "--no-incremental",
                               "--cache-dir", str(tmp_path / "cache"), *map(str, paths)], capture_output=True, text=True, env=env)

    examples = mypy(HERE.parents[1] / "examples" / "python")
    assert examples.returncode == 0, examples.stdout + examples.stderr
    wrong = tmp_path / "wrong.py"
    wrong.write_text("import torsomorph\n"
                     "r = torsomorph.fit(torsomorph.read_case('c.json'), soft_tissue='no')\n"
                     "torsomorph.default_params().solver.hessian = 'newton'\n")
    r = mypy(wrong)
    assert r.returncode == 1 and "wrong.py:2" in r.stdout and "wrong.py:3" in r.stdout, r.stdout
