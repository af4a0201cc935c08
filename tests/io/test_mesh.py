"""ParaView export (pd_implicit.io.mesh): meshio round trips in .vtu and .xdmf, cells, cracks, history.

Expected values: the displacements come from RESULT.npz (written by output.write_npz, a separate code
path); the resultants from resultants.resultant_fields (the NPZ does not hold them); cell counts and
the broken-bond fraction are derived by hand or by brute force in this file.
"""
from __future__ import annotations

import sys

import meshio
import numpy as np
import pytest

from conftest import PRESSURE_SS, write_scene
from pd_implicit.io import mesh as export
from pd_implicit.cli import main
from pd_implicit.core.grid import COMPONENTS
from pd_implicit.io.results import write_npz
from pd_implicit.pipeline import run
from pd_implicit.post.resultants import resultant_fields
from pd_implicit.errors import InputError, SceneError
from pd_implicit.scene import load_scene_text

# A central crack whose ends (x = +-0.33) are no lattice bond's crossing point of y = 0 (those are
# multiples of 0.1 / k, k <= 4 inside the horizon), so no count below hangs on an end-touching bond.
CRACK = '\n[[crack]]\nstart = [-0.33, 0.0]\nend = [0.33, 0.0]\n'
# both blocks loaded, so that every exported field is non-zero somewhere (in-plane N as well as M, Q)
BOTH_BLOCKS_CRACK = PRESSURE_SS + CRACK + '\n[[load]]\nkind = "edge_traction"\nedge = "top"\nvalue = 1.0\n' \
    '[[support]]\nedge = "left"\nkind = "simply_supported"\n'
# an edge crack along the line between point rows 0 and 1 (y = -0.8), from outside the left edge to x = 0
EDGE_CRACK = PRESSURE_SS + '\n[[crack]]\nstart = [-1.5, -0.8]\nend = [0.03, -0.8]\n'

try:
    import h5py  # noqa: F401
    HAVE_H5PY = True
except ImportError:  # pragma: no cover
    HAVE_H5PY = False
FORMATS = ["vtu", pytest.param("xdmf", marks=pytest.mark.skipif(not HAVE_H5PY, reason="meshio's XDMF needs h5py"))]


@pytest.fixture(scope="module")
def both_blocks():
    return run(load_scene_text(BOTH_BLOCKS_CRACK), fracture=False)


@pytest.fixture(scope="module")
def edge_crack():
    return run(load_scene_text(EDGE_CRACK), fracture=False)


def cells_of(mesh) -> dict:
    out = {}
    for c in mesh.cells:
        out.setdefault(c.type, []).append(c.data)
    return {k: np.concatenate(v) for k, v in out.items()}


@pytest.mark.parametrize("fmt", FORMATS)
def test_round_trip_every_field(tmp_path, both_blocks, fmt):
    res = both_blocks
    npz = tmp_path / "r.npz"
    write_npz(res, npz)
    written = export.write_mesh(res, tmp_path / f"r.{fmt}")
    assert written == [str(tmp_path / f"r.{fmt}"), str(tmp_path / f"r_cracks.{fmt}")]
    m = meshio.read(written[0])
    with np.load(npz) as z:
        pts, u = z["points"], z["u"]
    # vertices are the PD points themselves, in NPZ order, in the plane z = 0
    np.testing.assert_array_equal(m.points[:, :2], pts)
    np.testing.assert_array_equal(m.points[:, 2], 0.0)
    assert set(m.point_data) == set(export.FIELDS) | {"displacement"}
    for i, name in enumerate(COMPONENTS):
        np.testing.assert_allclose(m.point_data[name], u[:, i], rtol=1e-14, atol=0, err_msg=name)
    np.testing.assert_allclose(m.point_data["displacement"], u[:, :3], rtol=1e-14, atol=0)
    ref = resultant_fields(res)
    for src, dst in export.RESULTANT_NAMES.items():
        assert np.nanmax(np.abs(ref[src])) > 0, src  # a comparison of zeros would prove nothing
        np.testing.assert_allclose(m.point_data[dst], ref[src], rtol=1e-14, atol=0, err_msg=dst)
    assert np.abs(u).max(axis=0).min() > 0  # all five components loaded


@pytest.mark.parametrize("fmt", FORMATS)
def test_cells_and_crack_file(tmp_path, both_blocks, fmt):
    # 10 x 10 points -> 9 x 9 quads.  The crack y = 0, x in [-0.33, 0.33] crosses the vertical edges between
    # rows j = 4, 5 at x = -0.3, -0.1, 0.1, 0.3, which touch the 5 quads spanning x in [-0.5, 0.5] (their
    # diagonals cross y = 0 at x = +-0.4, +-0.2, 0: no others are cut): 81 - 5 = 76 quads, and every point
    # still belongs to one.
    written = export.write_mesh(both_blocks, tmp_path / f"r.{fmt}")
    c = cells_of(meshio.read(written[0]))
    assert set(c) == {"quad"} and len(c["quad"]) == 76
    pts = both_blocks.grid.points
    centres = pts[c["quad"]].mean(axis=1)
    gone = {(round(x, 6), round(y, 6)) for x in (-0.4, -0.2, 0.0, 0.2, 0.4) for y in (0.0,)}
    assert not gone & {(round(x, 6), round(y, 6)) for x, y in centres}
    cm = meshio.read(written[1])
    cc = cells_of(cm)
    assert set(cc) == {"line"} and len(cc["line"]) == 1
    np.testing.assert_allclose(cm.points[cc["line"][0]], [[-0.33, 0.0, 0.0], [0.33, 0.0, 0.0]])
    np.testing.assert_array_equal(cm.cell_data["crack_id"][0], [0])


# Edge crack y = -0.8 from x = -1.5 (outside) to 0.03: it crosses the vertical edges between rows 0 and 1
# at x = -0.9 ... -0.1, removing the 5 quads spanning x in [-0.9, 0.1].  Row-0 points x = -0.9 ... -0.1
# (indices 0..4) then belong to no quad and get vertex cells; the crack is clipped at x = -1.
LONELY = [0, 1, 2, 3, 4]


def test_mixed_quads_and_vertices_vtu(tmp_path, edge_crack):
    written = export.write_mesh(edge_crack, tmp_path / "e.vtu")
    m = meshio.read(written[0])
    c = cells_of(m)
    assert set(c) == {"quad", "vertex"}
    assert len(c["quad"]) == 76
    np.testing.assert_array_equal(np.sort(c["vertex"].ravel()), LONELY)
    np.testing.assert_allclose(m.point_data["w"], edge_crack.u[:, 2], rtol=1e-14, atol=0)
    cm = meshio.read(written[1])
    np.testing.assert_allclose(cm.points[:, :2], [[-1.0, -0.8], [0.03, -0.8]], atol=1e-15)


@pytest.mark.skipif(not HAVE_H5PY, reason="meshio's XDMF needs h5py")
def test_mixed_quads_and_vertices_xdmf(tmp_path, edge_crack):
    """XDMF Mixed topology as the XDMF model defines it: each cell is its type id followed by its nodes,
    with the node count after the id for Polyvertex (1) and Polyline (2); Quadrilateral is 5.  (meshio's
    reader drops that count for Polyvertex and cannot read this file; ParaView's XDMF reader can.)"""
    import xml.etree.ElementTree as ET

    import h5py

    written = export.write_mesh(edge_crack, tmp_path / "e.xdmf")
    root = ET.parse(written[0]).getroot()
    grid = root.find("Domain/Grid")
    topo = grid.find("Topology")
    assert topo.get("TopologyType") == "Mixed" and topo.get("NumberOfElements") == str(76 + 5)

    def data(item):
        fname, dset = item.text.strip().split(":")
        with h5py.File(tmp_path / fname, "r") as f:
            return f[dset.lstrip("/")][()]

    t = data(topo.find("DataItem")).ravel()
    quads, verts, r = [], [], 0
    while r < len(t):
        if t[r] == 5:
            quads.append(t[r + 1:r + 5])
            r += 5
        else:
            assert t[r] == 1 and t[r + 1] == 1, t[r:r + 3]
            verts.append(t[r + 2])
            r += 3
    assert len(quads) == 76 and sorted(verts) == LONELY
    attrs = {a.get("Name"): a for a in grid.findall("Attribute")}
    assert attrs["w"].get("Center") == "Node"
    np.testing.assert_array_equal(data(attrs["w"].find("DataItem")), edge_crack.u[:, 2])
    ref = resultant_fields(edge_crack)
    np.testing.assert_array_equal(data(attrs["M_yy"].find("DataItem")), ref["M_yy"])


def test_broken_bond_fraction_brute_force(both_blocks):
    g = both_blocks.grid
    ax, ay, bx, by = g.cracks[0]

    def crosses(p, q):  # proper or end-touching intersection with the single crack segment
        def o(a, b, c):
            return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
        A, B = (ax, ay), (bx, by)
        d1, d2, d3, d4 = o(A, B, p), o(A, B, q), o(p, q, A), o(p, q, B)
        return d1 * d2 < 0 and d3 * d4 <= 0

    frac = export.broken_bond_fraction(g)
    reach = g.delta + 0.5 * g.dx  # family: every existing point with xi < delta + dx/2
    for k in range(g.n_real):
        d = np.hypot(*(g.x - g.x[k]).T)
        nb = np.flatnonzero((d > 0) & (d < reach - 1e-9))
        broken = sum(crosses(g.x[k], g.x[j]) for j in nb)
        assert frac[k] == pytest.approx(broken / len(nb), abs=1e-15), k
    assert frac.max() > 0 and frac.min() == 0


def test_unknown_suffix_is_an_input_error(tmp_path, capsys):
    code = main(["solve", write_scene(tmp_path, PRESSURE_SS), "-q", "--vtu", str(tmp_path / "r.vtk7")])
    err = capsys.readouterr().err
    assert code == 2
    assert err.startswith("error: --vtu: unsupported file type '.vtk7'") and err.count("\n") == 1
    assert "Traceback" not in err


def test_xdmf_without_h5py_is_an_input_error(monkeypatch):
    monkeypatch.setitem(sys.modules, "h5py", None)  # makes "import h5py" raise ImportError
    with pytest.raises(InputError) as e:
        export.check_mesh_path("r.xdmf")
    # a command-line path, not the scene: an InputError that is not a SceneError
    assert not isinstance(e.value, SceneError)
    assert e.value.field == "--vtu" and "h5py" in e.value.message
    assert export.check_mesh_path("r.vtu") == "vtu"


@pytest.mark.skipif(not HAVE_H5PY, reason="the XDMF time series needs h5py")
def test_adr_history_time_series(tmp_path):
    from pd_implicit.linalg.adr import solve_adr

    res = run(load_scene_text(PRESSURE_SS), fracture=False, symmetry=False)
    b = res.blocks["out_of_plane"]
    adr = solve_adr(b.K, b.f, 1e-6, snapshots=[1e-1, 1e-3], progress=False)
    b.result.adr_info = adr.adr_info
    written = export.write_mesh(res, tmp_path / "h.vtu")
    assert written == [str(tmp_path / "h.vtu"), str(tmp_path / "h_history.xdmf")]
    with meshio.xdmf.TimeSeriesReader(written[1]) as r:
        points, cells = r.read_points_cells()
        assert r.num_steps == 2
        frames = [r.read_data(k) for k in range(r.num_steps)]
    np.testing.assert_array_equal(points[:, :2], res.grid.points)
    for (t, pd, _), (thr, _, _, usnap) in zip(frames, adr.adr_info["snapshots"]):
        assert t == pytest.approx(-np.log10(thr))  # t = -log10(threshold): 1, 3
        np.testing.assert_array_equal(pd["w"], usnap.reshape(-1, 3)[:, 0])
        np.testing.assert_array_equal(pd["theta_y"], usnap.reshape(-1, 3)[:, 2])
    assert [f[0] for f in frames] == pytest.approx([1.0, 3.0])
    # the frames differ (the state relaxes towards the solution)
    assert np.abs(frames[1][1]["w"] - frames[0][1]["w"]).max() > 0


def test_adr_history_of_a_symmetry_reduced_solve_is_for_the_whole_plate(tmp_path):
    # PRESSURE_SS is symmetric about both axes: the quarter plate is solved; the history frames are
    # mirrored onto every point of the whole plate, like the final solution (symmetry.expand)
    from pd_implicit.linalg.adr import solve_adr
    from pd_implicit.core.symmetry import expand

    res = run(load_scene_text(PRESSURE_SS), fracture=False)
    assert res.symmetry == ("x", "y")
    b = res.blocks["out_of_plane"]
    adr = solve_adr(b.K, b.f, 1e-6, snapshots=[1e-2], progress=False)
    b.result.adr_info = adr.adr_info
    frames = export.adr_frames(res)
    assert len(frames) == 1 and frames[0][1].shape == (res.grid.n_real, 5)
    ured = np.zeros((res.solve_grid.n_real, 5))
    ured[:, 2:] = adr.adr_info["snapshots"][0][3].reshape(-1, 3)
    np.testing.assert_array_equal(frames[0][1], expand(res.grid, res.solve_grid, ured))


def test_cli_adr_history_flag_writes_time_series(tmp_path):
    # solve --solver adr --vtu X --adr-history: one frame per decade of residual reached (1e-1 .. rtol)
    scene = tmp_path / "s.toml"
    scene.write_text(PRESSURE_SS.replace('method = "direct"', 'method = "adr"').replace("rtol = 1e-10", "rtol = 1e-4"))
    vtu = tmp_path / "r.vtu"
    assert main(["solve", str(scene), "--vtu", str(vtu), "--adr-history", "-q"]) == 0
    with meshio.xdmf.TimeSeriesReader(str(tmp_path / "r_history.xdmf")) as r:
        r.read_points_cells()
        assert r.num_steps == 4          # thresholds 1e-1, 1e-2, 1e-3, 1e-4
        t = [r.read_data(k)[0] for k in range(r.num_steps)]
    assert t == pytest.approx([1.0, 2.0, 3.0, 4.0])


def test_holes_file_carries_the_rim_hoop_resultants(tmp_path):
    # The rim file's N_tt is the nearest rim sample of pd_implicit.post.rim (the same numbers as SUMMARY.json's
    # holes): its largest value is the reported N_tt_max, and every vertex has a sample within two spacings.
    import meshio

    from pd_implicit.gallery import kirsch_plate
    from pd_implicit.pipeline import run

    res = run(load_scene_text(kirsch_plate(spacing=0.25, width=4.0, method="direct")), fracture=False)
    paths = export.write_mesh(res, tmp_path / "r.vtu")
    holes = meshio.read([p for p in paths if p.endswith("_holes.vtu")][0])
    assert set(holes.point_data) == {"N_tt", "rim_valid"}            # only the in-plane block is loaded
    assert holes.point_data["rim_valid"].min() == 1.0
    assert holes.point_data["N_tt"].max() == pytest.approx(res.holes[0]["N_tt_max"], rel=1e-12)
