"""The user's side of a Result (pd_implicit.pipeline.Result): plot, write_npz, write_vtu, write_json,
fracture_table, repr. Each delegates to pd_implicit.io; the expected values are the Result's own arrays and
TipResults (read back from the files written) and the io functions' own outputs."""
from __future__ import annotations

import json
import sys

import meshio
import numpy as np
import pytest

from conftest import PRESSURE_SS_CRACK
from pd_implicit.errors import InputError
from pd_implicit.io.results import TIP_KEYS, as_table, read_npz, summary_dict, tip_rows
from pd_implicit.pipeline import run
from pd_implicit.scene import load_scene_text


@pytest.fixture(scope="module")
def result():
    return run(load_scene_text(PRESSURE_SS_CRACK))     # 10 x 10 points, a central crack, two tips


def test_write_npz_round_trips_the_solution(result, tmp_path):
    path = result.write_npz(tmp_path / "r.npz")
    data = read_npz(path)
    np.testing.assert_array_equal(data["u"], result.u)
    np.testing.assert_array_equal(data["points"], result.grid.points)
    assert "M_xx" in data


def test_write_vtu_writes_the_plate_and_its_cracks(result, tmp_path):
    paths = result.write_vtu(tmp_path / "r.vtu")
    assert str(tmp_path / "r.vtu") in paths and any("crack" in p for p in paths)
    mesh = meshio.read(tmp_path / "r.vtu")
    assert len(mesh.points) == result.grid.n_real
    np.testing.assert_allclose(mesh.point_data["w"], result.u[:, 2])
    with pytest.raises(InputError):
        result.write_vtu(tmp_path / "r.txt")               # not a mesh format: the exporter's own error


def test_write_json_is_the_summary(result, tmp_path):
    got = json.loads(open(result.write_json(tmp_path / "s.json")).read())
    want = json.loads(json.dumps(summary_dict(result)))
    assert got["fracture"] == want["fracture"] and got["dofs"] == want["dofs"]


def test_plot_writes_a_picture_or_returns_the_figure(result, tmp_path):
    path = result.plot("w", tmp_path / "w.png", dpi=40)
    with open(path, "rb") as fh:
        assert fh.read(8) == b"\x89PNG\r\n\x1a\n"
    import matplotlib.pyplot as plt

    fig = result.plot("M_yy")
    assert fig.axes and "M_yy" in fig.axes[0].get_title()
    plt.close(fig)
    with pytest.raises(InputError) as exc:
        result.plot("nope")
    assert exc.value.field == "field" and "available: u, v, w" in str(exc.value)


def test_field_is_the_npz_column(result, tmp_path):
    data = read_npz(result.write_npz(tmp_path / "r.npz"))
    np.testing.assert_array_equal(result.field("w"), result.u[:, 2])
    np.testing.assert_array_equal(result.field("M_yy"), data["M_yy"])
    with pytest.raises(InputError):
        result.field("nope")


def test_fracture_table_has_a_row_per_tip_with_the_summary_means(result, monkeypatch):
    rows = tip_rows(result)
    assert len(rows) == len(result.fracture) == 2
    for row, tip in zip(rows, result.fracture):
        assert (row["x"], row["y"]) == tuple(tip["tip"])
        for k in TIP_KEYS:
            assert row[k] == tip[k]
        assert row["K1_spread"] == pytest.approx((max(tip["K1"]) - min(tip["K1"])) / abs(tip["K1_mean"]))
        assert row["K_I_spread"] is None                 # pressure only: no membrane K
    monkeypatch.setitem(sys.modules, "pandas", None)     # without pandas: the list of dicts
    assert result.fracture_table() == rows


def test_as_table_is_a_dataframe_with_pandas():
    pd = pytest.importorskip("pandas")
    df = as_table([{"a": 1, "b": 2.0}, {"a": 3, "b": 4.0}])
    assert isinstance(df, pd.DataFrame) and list(df.columns) == ["a", "b"] and df["a"].tolist() == [1, 3]


def test_repr_says_what_was_solved(result):
    text = repr(result)
    b = result.blocks["out_of_plane"]
    assert text.startswith("Result: plate 2 x 2 x 0.5")
    assert f"out_of_plane: {b.system.n:,} DOFs by {b.result.method}" in text
    assert "converged" in text and "quarter" in text and "1 crack(s)" in text
    assert f"K1 {result.fracture[0]['K1_mean']:.4g}" in text


def test_repr_lists_the_holes_rim_values():
    from pd_implicit.scene import make_scene

    scene = make_scene(plate=dict(width=2.0, length=2.0, thickness=0.1), material=dict(E=1.0e3, nu=0.3),
                       discretization=dict(spacing=0.1), hole=[dict(shape="circle", center=(0, 0), radius=0.3)],
                       load=[dict(kind="edge_traction", edge=e, value=1.0) for e in ("top", "bottom")],
                       solver=dict(method="direct"))
    res = run(scene)
    hole = res.holes[0]
    assert f"hole 0 at (0, 0): N_tt max {hole['N_tt_max']:.4g} at {hole['N_tt_angle_deg']:.1f} deg" in repr(res)
    assert f"(SCF {hole['scf_membrane']:.4g})" in repr(res)
