"""Result files (pd_implicit.io.results): SUMMARY.json's keys and JSON safety, the RESULT.npz round trip,
the reader's errors, the terminal summary."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from conftest import PRESSURE_SS_CRACK
from pd_implicit.errors import InputError, SceneError
from pd_implicit.io.results import format_summary, json_safe, read_npz, summary_dict, write_json, write_npz
from pd_implicit.pipeline import run
from pd_implicit.scene import load_scene_text


@pytest.fixture(scope="module")
def result():
    return run(load_scene_text(PRESSURE_SS_CRACK))


def test_summary_has_the_interface_keys_and_is_json(result, tmp_path):
    s = summary_dict(result)
    # shared/interface.md, "SUMMARY.json (keys that must be there)"
    for k in ("points", "dofs", "nnz", "blocks", "solver", "timings_s", "peak_memory_mb", "fracture"):
        assert k in s, k
    assert s["points"] == 100 and s["dofs"] == 25 * 3          # the quarter of a 10 x 10 plate is solved
    assert s["symmetry"]["reduction"] == "quarter"
    tip = s["fracture"][0]
    for k in ("tip", "direction", "domains", "J", "J_plate", "J_membrane", "K1", "K_I", "J_mean", "K1_mean", "K_I_mean"):
        assert k in tip, k
    assert tip["K1_mean"] == pytest.approx(float(np.mean(tip["K1"])), rel=1e-15)
    write_json(s, tmp_path / "s.json")
    assert json.loads((tmp_path / "s.json").read_text()) == json.loads(json.dumps(s))


def test_json_safe_turns_non_finite_numbers_into_null():
    out = json_safe({"a": float("nan"), "b": [1.0, float("inf"), np.float64(2.0)], "c": (np.float32(3.0),)})
    assert out == {"a": None, "b": [1.0, None, 2.0], "c": [3.0]}
    assert json.dumps(out) == '{"a": null, "b": [1.0, null, 2.0], "c": [3.0]}'


def test_npz_round_trip(result, tmp_path):
    p = tmp_path / "r.npz"
    write_npz(result, p)
    d = read_npz(p)
    np.testing.assert_array_equal(d["points"], result.grid.points)
    np.testing.assert_array_equal(d["u"], result.u)
    assert bool(d["converged"]) and float(d["spacing"]) == 0.2 and d["cracks"].shape == (1, 4)
    np.testing.assert_array_equal(d["M_xx"], result.kinematics.M[:, 0, 0])


def test_reader_errors_name_the_argument_and_are_not_scene_errors(tmp_path):
    bad = tmp_path / "bad.npz"
    bad.write_text("not a zip")
    for path in (bad, tmp_path / "missing.npz"):
        with pytest.raises(InputError) as e:
            read_npz(path)
        assert e.value.field == "RESULT.npz" and not isinstance(e.value, SceneError)


def test_terminal_summary_says_what_was_solved(result):
    text = format_summary(result)
    assert "DOFs 75 (out_of_plane)" in text and "converged" in text and "fracture parameters" in text
    assert math.isfinite(result.fracture[0]["K1_mean"])


def test_holes_are_drawn_in_the_files(tmp_path):
    # issue 15: the NPZ carries the holes' rims (segments inside the plate), the VTU a <stem>_holes file with
    # one line cell per rim segment (an ellipse as 96 sides, a circle crossing the outline clipped to it),
    # and the plate file has no quad with a corner in a hole
    import meshio

    from pd_implicit.gallery import HOLES_SCENE
    from pd_implicit.io.mesh import write_mesh
    from pd_implicit.io.results import read_npz, write_npz
    from pd_implicit.pipeline import run
    from pd_implicit.scene import load_scene_text

    r = run(load_scene_text(HOLES_SCENE.replace("spacing = 0.0125", "spacing = 0.05")), fracture=False)
    write_npz(r, tmp_path / "r.npz")
    d = read_npz(tmp_path / "r.npz")
    assert d["hole_rims"].shape == (3 * 96, 4)
    written = write_mesh(r, tmp_path / "r.vtu")
    assert str(tmp_path / "r_holes.vtu") in written
    m = meshio.read(tmp_path / "r_holes.vtu")
    assert sorted(set(m.cell_data["hole_id"][0].tolist())) == [0, 1, 2]
    plate = meshio.read(tmp_path / "r.vtu")
    quads = plate.cells_dict["quad"]
    assert quads.max() < r.grid.n_real
