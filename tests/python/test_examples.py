"""The Python examples run as a researcher runs them (no display: matplotlib's Agg backend)
and write what they say."""

import csv
import importlib.util
import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples" / "python"

needs_pandas = pytest.mark.skipif(importlib.util.find_spec("pandas") is None, reason="pandas is not installed (Debian: python3-pandas)")
needs_matplotlib = pytest.mark.skipif(importlib.util.find_spec("matplotlib") is None,
                                      reason="matplotlib is not installed (Debian: python3-matplotlib)")


def run(script, *args):
    env = os.environ.copy()
    env["MPLBACKEND"] = "Agg"
    r = subprocess.run([sys.executable, str(EXAMPLES / script), *args], capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


@needs_pandas
@needs_matplotlib
def test_the_stiffness_sweep_draws_its_figure(tmp_path):
    out = run("stiffness_sweep.py", "--out", str(tmp_path), "--resolution", "coarse", "--scales", "0.5", "2")
    png = (tmp_path / "sweep.png").read_bytes()
    assert png.startswith(b"\x89PNG\r\n\x1a\n") and len(png) > 10_000
    table = rows(tmp_path / "sweep.csv")
    assert len(table) == 4 and {r["joints.stiffness_scale"] for r in table} == {"0.5", "2.0"}
    assert all(r["converged"] == "True" for r in table)
    assert "figure:" in out


@needs_pandas
def test_the_ablation_table_has_both_variants(tmp_path):
    out = run("ablation_table.py", "--out", str(tmp_path), "--count", "2", "--phantom-resolution", "coarse", "--resolution", "coarse")
    table = rows(tmp_path / "errors.csv")
    assert {"metric", "no_tissue", "soft_tissue"} <= set(table[0])
    cobb = next(r for r in table if r["metric"] == "MT_Cobb_deg")
    assert 0.0 < float(cobb["soft_tissue"]) < 10.0  # degrees against the truth
    assert len(rows(tmp_path / "phantoms.csv")) == 2 and len(rows(tmp_path / "runs.csv")) == 4
    assert "2 phantoms, 4 fits" in out
