"""torsomorph.Params: typed attributes in the params-file layout, checked when set, and the
file round trip through the command."""

import copy
import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

import torsomorph

ROOT = pathlib.Path(__file__).resolve().parents[2]
COMMAND = os.environ.get("TORSOMORPH_COMMAND", str(ROOT / "build" / "torsomorph"))


def test_the_defaults_are_the_commands():
    printed = json.loads(subprocess.run([COMMAND, "params"], check=True, capture_output=True, text=True).stdout)
    assert torsomorph.default_params().to_dict() == printed
    assert torsomorph.Params() == torsomorph.default_params()


def test_every_section_is_typed_and_editable():
    p = torsomorph.default_params()
    assert isinstance(p.weights.apex, torsomorph.WeightRow)
    assert p.weights.apex.rotation_Nm_per_rad == (1e12, 1e12, 1e12)
    p.weights.apex.translation_N_per_m = np.array([1.0, 2.0, 3.0])  # NumPy values are taken as numbers
    p.weights.other.rotation_Nm_per_rad = (10, 20, 30)
    p.weights.apex_min_cobb_deg = np.float32(12.5)
    p.targets.apical_rotation_per_cobb = 0.3
    p.joints.stiffness_scale = np.int64(2)
    p.joints.segment_scales["costovertebral"].rotation = (4.0, 4.0, 4.0)
    p.materials.soft_tissue.youngs_modulus_Pa = 12e3
    p.materials.costal_cartilage.poisson_ratio = 0.35
    p.contact.enabled = True
    p.contact.activation_distance_mm = 1.5
    p.solver.max_iterations = 40
    p.solver.hessian = "projected"
    d = p.to_dict()
    assert d["weights"]["apex"]["translation_N_per_m"] == [1.0, 2.0, 3.0]
    assert d["weights"]["other"]["rotation_Nm_per_rad"] == [10.0, 20.0, 30.0]
    assert d["weights"]["apex_min_cobb_deg"] == 12.5
    assert d["targets"]["apical_rotation_per_cobb"] == 0.3
    assert d["joints"]["stiffness_scale"] == 2.0
    assert d["joints"]["segment_scales"]["costovertebral"]["rotation"] == [4.0, 4.0, 4.0]
    assert d["joints"]["segment_scales"]["thoracic"]["rotation"] == [1.0, 1.0, 1.0]
    assert d["materials"]["soft_tissue"]["youngs_modulus_Pa"] == 12e3
    assert d["materials"]["costal_cartilage"]["poisson_ratio"] == 0.35
    assert d["contact"] == {"enabled": True, "activation_distance_mm": 1.5, "stiffness": 3e8}
    assert d["solver"]["max_iterations"] == 40 and d["solver"]["hessian"] == "projected"
    assert set(p.joints.segment_scales) == set(d["joints"]["segment_scales"])


@pytest.mark.parametrize("edit, location", [
    (lambda p: setattr(p.solver, "hessian", "newton"), "solver.hessian"),
    (lambda p: setattr(p.solver, "max_iterations", 2.5), "solver.max_iterations"),
    (lambda p: setattr(p.joints, "stiffness_scale", 0.0), "joints.stiffness_scale"),
    (lambda p: setattr(p.joints, "stiffness_scale", "2"), "joints.stiffness_scale"),
    (lambda p: setattr(p.materials.soft_tissue, "poisson_ratio", 0.5), "materials.soft_tissue.poisson_ratio"),
    (lambda p: setattr(p.materials.soft_tissue, "youngs_modulus_Pa", float("nan")), "materials.soft_tissue.youngs_modulus_Pa"),
    (lambda p: setattr(p.weights.apex, "rotation_Nm_per_rad", (1.0, 2.0)), "weights.apex.rotation_Nm_per_rad"),
    (lambda p: setattr(p.weights.pelvis, "translation_N_per_m", (1.0, -2.0, 3.0)), "weights.pelvis.translation_N_per_m[1]"),
    (lambda p: setattr(p.contact, "enabled", 1), "contact.enabled"),
])
def test_a_bad_value_is_refused_with_its_path_and_changes_nothing(edit, location):
    p = torsomorph.default_params()
    before = p.to_dict()
    with pytest.raises(torsomorph.InputError) as e:
        edit(p)
    assert e.value.location == location, e.value
    assert p.to_dict() == before


def test_a_misspelt_attribute_is_an_attribute_error():
    p = torsomorph.default_params()
    with pytest.raises(AttributeError):
        p.joints.stifness_scale = 2.0
    with pytest.raises(AttributeError):
        p.solver.tolerance  # noqa: B018


def test_sections_edit_their_parameters_and_copies_are_independent():
    p = torsomorph.default_params()
    joints = p.joints
    q = p.copy()
    r = copy.deepcopy(p)
    joints.stiffness_scale = 5.0
    assert p.joints.stiffness_scale == 5.0
    assert q.joints.stiffness_scale == 1.0 and r.joints.stiffness_scale == 1.0
    assert p != q and q == r


def test_the_file_round_trip_goes_through_the_command(tmp_path):
    p = torsomorph.default_params()
    p.joints.stiffness_scale = 3.0
    p.materials.thoracic_cavity.youngs_modulus_Pa = 5000.0
    f = tmp_path / "params.json"
    p.write(f)
    assert torsomorph.read_params(f) == p
    with pytest.raises(torsomorph.InputError):
        p.write(f)  # an existing file is kept ...
    p.joints.stiffness_scale = 4.0
    p.write(f, overwrite=True)  # ... unless asked
    assert torsomorph.read_params(f).joints.stiffness_scale == 4.0
    # The command reads the file written.
    case = ROOT / "examples" / "rt_ll.json"
    out = tmp_path / "fit"
    subprocess.run([COMMAND, "fit", str(case), "--params", str(f), "--resolution", "coarse", "--no-soft-tissue", "--quiet",
                    "--out", str(out)], check=True)
    assert (out / "metrics.json").is_file()
    bad = tmp_path / "bad.json"
    bad.write_text('{"joints": {"stiffness_scale": -1}}')
    with pytest.raises(torsomorph.InputError) as e:
        torsomorph.read_params(bad)
    assert e.value.file.endswith("bad.json") and e.value.location == "joints.stiffness_scale"


def test_from_dict_takes_any_subset_and_refuses_unknown_keys():
    p = torsomorph.Params.from_dict({"solver": {"max_iterations": 7}})
    assert p.solver.max_iterations == 7 and p.joints.stiffness_scale == 1.0
    with pytest.raises(torsomorph.InputError) as e:
        torsomorph.Params.from_dict({"solver": {"max_iteration": 7}}, name="mine.json")
    assert e.value.file == "mine.json"
