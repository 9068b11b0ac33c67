"""Phantoms, the ablation and tables through Python against the commands that make the same
studies: the same patient, the same truth, the same errors."""

import csv
import json
import math
import os
import pathlib
import subprocess
import sys

import pytest

import torsomorph

ROOT = pathlib.Path(__file__).resolve().parents[2]
COMMAND = os.environ.get("TORSOMORPH_COMMAND", str(ROOT / "build" / "torsomorph"))


def records(rows):
    return rows.to_dict("records") if hasattr(rows, "to_dict") else rows


@pytest.fixture(scope="module")
def phantom():
    return torsomorph.phantom(3, resolution="coarse", mt_cobb_deg=30.0, convex="left")


@pytest.fixture(scope="module")
def tissue():
    return torsomorph.template(resolution="coarse", soft_tissue=True)


def test_a_phantom_measures_its_named_values(phantom):
    assert phantom.id == "phantom-3" and phantom.seed == 3
    assert abs(phantom.truth["MT_Cobb_deg"] - 30.0) < 0.1
    main = [c for c in phantom.truth_curves if c["main_thoracic"]]
    assert main and main[0]["convex_side"] == "left"
    assert phantom.case.levels[0] == "T1"
    assert phantom.bone_poses.shape == (len(phantom.bone_names), 4, 4)
    assert phantom.description["seed"] == 3


def test_a_phantom_is_the_commands_patient(phantom, tmp_path):
    out = tmp_path / "cli"
    subprocess.run([COMMAND, "phantom", "--seed", "3", "--resolution", "coarse", "--mt-cobb", "30", "--convex", "left", "--quiet",
                    "--out", str(out)], check=True)
    mine = pathlib.Path(phantom.write(tmp_path / "py"))
    assert (mine / "case.json").read_text() == (out / "case.json").read_text()
    truth = json.loads((out / "truth" / "metrics.json").read_text())["metrics"]
    assert json.loads((mine / "truth" / "metrics.json").read_text())["metrics"] == truth
    assert set(truth) == set(phantom.truth)
    for name, value in truth.items():
        assert math.isclose(phantom.truth[name], value, rel_tol=1e-12, abs_tol=1e-12), name
    assert sorted(p.name for p in (mine / "truth").iterdir()) == sorted(p.name for p in (out / "truth").iterdir())


def test_named_values_out_of_reach_or_unknown_raise_input_error():
    with pytest.raises(torsomorph.InputError) as e:
        torsomorph.phantom(1, mt_cobb_deg=120.0)
    assert "mt_cobb_deg" in e.value.problem
    with pytest.raises(torsomorph.InputError) as e:
        torsomorph.phantom(1, mt_cob_deg=30.0)
    assert e.value.location == "mt_cob_deg"
    with pytest.raises(torsomorph.InputError):
        torsomorph.phantom(1, convex="up")
    with pytest.raises(torsomorph.InputError):
        torsomorph.phantom(1, avt_lumbar_mm=10.0, tll_cobb_deg=None, mt_cobb_deg=30.0, resolution="coarse", id="x\ny")


def test_a_cohort_and_its_table():
    cohort = torsomorph.cohort(5, 2, jobs=2, resolution="coarse")
    assert [p.seed for p in cohort] == [5, 6]
    alone = torsomorph.phantom(6, resolution="coarse")
    assert cohort[1].truth == alone.truth  # the same patient made alone or in a cohort
    rows = records(torsomorph.phantom_table(cohort))
    assert [r["seed"] for r in rows] == [5, 6]
    assert rows[0]["MT_Cobb_deg"] == cohort[0].truth["MT_Cobb_deg"] and 11.0 <= rows[0]["age_years"] <= 17.0


def test_the_ablation_gives_the_commands_errors(phantom, tissue, tmp_path):
    folder = pathlib.Path(phantom.write(tmp_path / "patient"))
    rows = records(torsomorph.ablation([phantom], template=tissue))
    assert [r["variant"] for r in rows] == ["soft_tissue", "no_tissue"]
    assert all(r["converged"] for r in rows) and rows[0]["reference"] == "truth"
    # The same study on the written case (its truth/ beside it) by the command.
    out = tmp_path / "ablation"
    subprocess.run([COMMAND, "ablation", str(folder / "case.json"), "--resolution", "coarse", "--jobs", "1", "--quiet", "--out", str(out)],
                   check=True)
    with open(out / "errors.csv") as f:
        cli = [r for r in csv.DictReader(line for line in f if not line.startswith("#")) if r["value"]]
    assert cli
    by = {r["variant"]: r for r in rows}
    for r in cli:
        assert math.isclose(by[r["variant"]]["error_" + r["metric"]], float(r["error"]), rel_tol=1e-4, abs_tol=1e-4), r
    # And the same on the written file through Python.
    again = records(torsomorph.ablation([folder / "case.json"], template=tissue))
    assert again[0]["MT_Cobb_deg"] == rows[0]["MT_Cobb_deg"] and again[0]["reference"] == "truth"


def test_the_ablation_needs_tissue_and_cases():
    with pytest.raises(torsomorph.InputError):
        torsomorph.ablation([ROOT / "examples" / "rt_ll.json"], template=torsomorph.template("coarse", soft_tissue=False))
    with pytest.raises(torsomorph.InputError):
        torsomorph.ablation([])


def test_tables_are_lists_of_dicts_without_pandas():
    code = (
        "import sys; sys.modules['pandas'] = None\n"
        "import torsomorph\n"
        "rows = torsomorph.phantom_table([torsomorph.phantom(2, resolution='coarse')])\n"
        "assert isinstance(rows, list) and isinstance(rows[0], dict) and rows[0]['seed'] == 2, rows\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, env=os.environ.copy())


def test_a_sweep_is_checked_like_the_commands_before_any_work():
    case = ROOT / "examples" / "rt_ll.json"
    for grid, words in [({}, "empty"), ({"joints.stiffness_scale": []}, "no values"),
                        ({"joints.stiffness_scale": [float("nan")]}, "finite"),
                        ({"joints.stiffness_scale ": [2.0]}, "numeric key"),
                        ({"weights.apex.rotation_Nm_per_rad[1]": [1.0], "weights.apex.rotation_Nm_per_rad.1": [2.0]}, "same parameter"),
                        ({"joints.stiffness_scale": list(range(1, 101)), "solver.max_iterations": list(range(1, 101))}, "max_fits")]:
        with pytest.raises(torsomorph.InputError) as e:
            torsomorph.sweep([case], grid, soft_tissue=False, resolution="coarse")
        assert words in str(e.value), (grid.keys(), str(e.value))
    with pytest.raises(TypeError) as e:
        torsomorph.sweep([42], {"joints.stiffness_scale": [1.0]})
    assert "cases[0]" in str(e.value)


def test_ctrl_c_stops_a_study_and_raises_keyboard_interrupt():
    # A sweep of 400 fits (minutes) in a child process, interrupted after its first fits.
    code = (
        "import signal, threading, time, torsomorph\n"
        "t = torsomorph.template('coarse', soft_tissue=False)\n"
        "threading.Timer(1.5, lambda: signal.raise_signal(signal.SIGINT)).start()\n"
        "t0 = time.monotonic()\n"
        "try:\n"
        "    torsomorph.sweep([sys_case], {'joints.stiffness_scale': [0.5 + i / 100 for i in range(400)]}, template=t,\n"
        "                     soft_tissue=False, max_fits=400)\n"
        "    print('finished')\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted after %.1f s' % (time.monotonic() - t0))\n"
    ).replace("sys_case", repr(str(ROOT / "examples" / "rt_ll.json")))
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=os.environ.copy(), timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    assert r.stdout.startswith("interrupted"), r.stdout
    assert float(r.stdout.split()[2]) < 10.0  # the fits under way end, no new one starts
