"""Symmetry reduction (pd_implicit/core/symmetry.py): detection, and the half/quarter model (mirror planes) or
the half model (half-turn about the centre) is the same discrete problem as the whole plate.

Expected values: the whole-plate solve of the same scene (an independent computation through the
unreduced path), to 1e-6 relative as issue 8 asks; with the direct solver both are exact to
round-off, so the observed agreement is ~1e-12.
"""
from __future__ import annotations

import json

import numpy as np
import pytest

from pd_implicit.cli import main
from pd_implicit.pipeline import run
from pd_implicit.scene import load_scene_text
from pd_implicit.core.symmetry import detect


def scene_toml(cracks=(), supports=(("bottom", "simply_supported"), ("top", "simply_supported")),
               loads=(("pressure", None, 1.0),), width=2.0, length=2.0, spacing=0.1, nu=0.3, extra=""):
    s = [f"[plate]\nwidth = {width}\nlength = {length}\nthickness = 0.2\n",
         f"[material]\nE = 1000.0\nnu = {nu}\n", f"[discretization]\nspacing = {spacing}\n{extra}",
         "[solver]\nmethod = \"direct\"\nrtol = 1e-10\n",
         "[fracture]\ndomains = [[2, 4], [2, 5]]\n"]
    for a, b in cracks:
        s.append(f"[[crack]]\nstart = [{a[0]}, {a[1]}]\nend = [{b[0]}, {b[1]}]\n")
    for e, k in supports:
        s.append(f"[[support]]\nedge = \"{e}\"\nkind = \"{k}\"\n")
    for kind, edge, val in loads:
        s.append(f"[[load]]\nkind = \"{kind}\"\nvalue = {val}\n" + (f"edge = \"{edge}\"\n" if edge else ""))
    return "\n".join(s)


def scene(*args, **kw):
    return load_scene_text(scene_toml(*args, **kw))


CENTRAL = [((-0.5, 0.0), (0.5, 0.0))]


def test_detect():
    assert detect(scene(CENTRAL)) == ("x", "y")
    # an edge crack from the left edge: mirror about y = 0 only
    assert detect(scene([((-1.5, 0.0), (-0.4, 0.0))])) == ("y",)
    # a crack off the x axis: mirror about x = 0 only
    assert detect(scene([((-0.5, 0.3), (0.5, 0.3))])) == ("x",)
    # an inclined crack is point-symmetric, not mirror-symmetric: the half-turn reduction
    assert detect(scene([((-0.5, -0.2), (0.5, 0.2))])) == ("point",)
    # different supports left and right break the x mirror
    sup = (("bottom", "simply_supported"), ("top", "simply_supported"), ("left", "clamped"))
    assert detect(scene(CENTRAL, supports=sup)) == ("y",)
    # unequal edge moments on top and bottom break the y mirror
    loads = (("edge_moment", "top", 1.0), ("edge_moment", "bottom", 2.0))
    assert detect(scene(CENTRAL, loads=loads)) == ("x",)
    # an odd number of cells puts a column of points on the plane: not reduced
    assert detect(scene(CENTRAL, width=2.1)) == ("y",)
    # an unsupported plate is reduced too (the planes hold the rigid motions that are not symmetric)
    loads = (("edge_traction", "left", 1.0), ("edge_traction", "right", 1.0))
    assert detect(scene(supports=(), loads=loads)) == ("x", "y")
    assert detect(scene([((-1.5, 0.0), (-0.4, 0.0))], supports=(), loads=loads)) == ("y",)


def _compare(sc, expect_planes, tol=1e-6):
    red = run(sc)
    full = run(sc, symmetry=False)
    assert red.symmetry == expect_planes and full.symmetry == ()
    parts = 2 if expect_planes == ("point",) else 2 ** len(expect_planes)
    assert red.solve_grid.n_real * parts == full.grid.n_real
    assert red.dofs * parts == full.dofs
    np.testing.assert_array_equal(red.grid.points, full.grid.points)
    scale = np.abs(full.u).max(axis=0)
    scale[scale == 0] = 1.0
    err = np.abs(red.u - full.u).max(axis=0) / scale
    assert err.max() < tol, err
    assert len(red.fracture) == len(full.fracture)
    for a, b in zip(red.fracture, full.fracture):
        assert a["tip"] == b["tip"]
        for key in ("J", "K1", "K_I"):
            ref = max(np.abs(b[key]).max(), 1e-300)
            assert np.abs(np.subtract(a[key], b[key])).max() <= tol * ref, (key, a[key], b[key])
    return red, full


def test_quarter_model_central_crack_pressure():
    red, full = _compare(scene(CENTRAL), ("x", "y"))
    assert red.fracture and red.fracture[0]["J"][0] > 0


def test_half_model_edge_crack_edge_moment():
    loads = (("edge_moment", "top", 1.0), ("edge_moment", "bottom", 1.0))
    _compare(scene([((-1.5, 0.0), (-0.4, 0.0))], loads=loads), ("y",))


def test_quarter_model_both_blocks_clamped_and_traction():
    # clamped left/right, simply supported top/bottom, pressure and in-plane tension on top/bottom
    sup = (("left", "clamped"), ("right", "clamped"), ("bottom", "simply_supported"), ("top", "simply_supported"))
    loads = (("pressure", None, 1.0), ("edge_traction", "top", 5.0), ("edge_traction", "bottom", 5.0))
    red, full = _compare(scene(CENTRAL, supports=sup, loads=loads), ("x", "y"))
    assert np.abs(full.u[:, 1]).max() > 0 and np.abs(full.u[:, 2]).max() > 0   # both blocks excited


HOLE = '\n[[hole]]\nshape = "circle"\ncenter = [0.0, 0.0]\nradius = 0.3\n'
TENSION = (("edge_traction", "top", 1.0), ("edge_traction", "bottom", 1.0))
BENDING = (("edge_moment", "top", 1.0), ("edge_moment", "bottom", 1.0))


@pytest.mark.parametrize("cracks, loads, planes, modes", [
    ((), TENSION, ("x", "y"), 0),                              # in plane: both planes hold all three motions
    ([((0.0, 0.0), (0.7, 0.0))], TENSION, ("y",), 1),          # a crack from the hole: the x translation is left
    ((), BENDING, ("x", "y"), 1),                              # out of plane: w = 1 is left
    ([((0.0, 0.0), (0.7, 0.0))], BENDING, ("y",), 2),          # w = 1 and w = x are left
])
def test_free_plate_reduced(cracks, loads, planes, modes):
    """An unsupported plate with a hole under self-equilibrated loads: the reduced model keeps only the rigid
    motions that are their own mirror images (``modes`` of them: counted from the signs of the mirrored
    layer, core.modes.rigid_modes), removes those, and gives the whole plate's minimum-norm solution."""
    sc = load_scene_text(scene_toml(cracks, supports=(), loads=loads) + HOLE)
    red, full = _compare(sc, planes)
    blk = next(iter(red.blocks.values()))
    assert (0 if blk.system.nullspace is None else blk.system.nullspace.shape[1]) == modes
    assert next(iter(full.blocks.values())).system.nullspace.shape[1] == 3


def test_free_plate_reduced_adr():
    """The same with ADR (no modes left on the quarter plate: a definite system, no pins)."""
    sc = load_scene_text(scene_toml(supports=(), loads=TENSION).replace('"direct"', '"adr"').replace("1e-10", "1e-9")
                         + HOLE)
    red, full = run(sc), run(sc, symmetry=False)
    assert red.symmetry == ("x", "y") and red.converged and full.converged
    # both to rtol 1e-9 of |f|: the fields agree to about the solver's tolerance times the condition number
    assert np.abs(red.u - full.u).max() <= 1e-5 * np.abs(full.u).max()


def test_cli_no_symmetry_and_summary(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(scene_toml(CENTRAL))
    out = {}
    for flag in ([], ["--no-symmetry"]):
        js = tmp_path / f"s{len(flag)}.json"
        assert main(["solve", str(path), "--json", str(js), "-q"] + flag) == 0
        out[len(flag)] = json.loads(js.read_text())
    assert out[0]["symmetry"]["reduction"] == "quarter" and out[0]["symmetry"]["points_solved"] == 100
    assert out[1]["symmetry"]["reduction"] == "none" and out[1]["symmetry"]["points_solved"] == 400
    assert out[0]["points"] == out[1]["points"] == 400
    assert out[0]["dofs"] == 300 and out[1]["dofs"] == 1200
    # the scene key switches it off too
    path.write_text(scene_toml(CENTRAL, extra="symmetry = false\n"))
    js = tmp_path / "s2.json"
    assert main(["solve", str(path), "--json", str(js), "-q"]) == 0
    assert json.loads(js.read_text())["symmetry"]["reduction"] == "none"


def test_reduction_can_fail_when_mirror_signs_are_wrong(monkeypatch):
    # the comparison above is a real test: with a wrong mirror sign on theta_y the quarter model
    # solves a different problem and no longer matches the whole plate (the signs live in core.ghosts)
    import pd_implicit.core.ghosts as d

    monkeypatch.setattr(d, "SYM_SIGNS_X", d.SYM_SIGNS_X * np.array([1, 1, 1, 1, -1.0]))
    with pytest.raises(AssertionError):
        _compare(scene(CENTRAL), ("x", "y"))


def test_cracks_through_lines_of_points_are_not_reduced_wrongly():
    # two vertical cracks through the point columns x = +-0.05 (points at (i + 1/2) 0.1 - 1): the side
    # rule for points on a crack line (bond_cut) is not mirror-invariant, so the bond mask is not
    # symmetric about x = 0 and the x-reduction must be refused (found in review: the reduced solve
    # differed from the whole plate by 4-90 %); the y mirror still holds
    cr = [((0.05, -0.3), (0.05, 0.3)), ((-0.05, -0.3), (-0.05, 0.3))]
    sc = scene(cr)
    assert detect(sc) == ("x", "y")                  # geometry alone looks symmetric
    from pd_implicit.core.grid import build_grid

    assert detect(sc, build_grid(sc)) == ("y",)      # the masks say otherwise
    _compare(sc, ("y",))


def test_crack_direction_does_not_matter():
    # the same segment given end-to-start cuts the same bonds (bond_cut orients cracks canonically)
    a = run(scene([((0.05, -0.3), (0.05, 0.3))]), symmetry=False)
    b = run(scene([((0.05, 0.3), (0.05, -0.3))]), symmetry=False)
    np.testing.assert_array_equal(a.grid.fam_j, b.grid.fam_j)
    np.testing.assert_array_equal(a.u, b.u)


# ------------------------------------------------------------------ half-turn (point) symmetry
INCLINED = [((-0.5, -0.2), (0.5, 0.2))]      # the seed's section 4.4 crack: point-symmetric, no mirror
DIAGONAL = [((-0.5, -0.5), (0.5, 0.5))]      # at 45 degrees through the points (k + 1/2) 0.1 on y = x


def _families_as_on_whole_plate(sc):
    """Every plate point of the half-turn grid has the family (the offsets of its intact bonds) it has on the
    whole plate: the criterion that makes the reduction the same discrete problem."""
    from pd_implicit.core.grid import build_grid

    full, red = build_grid(sc), build_grid(sc, symmetry=("point",))
    fp = full.point_of_cell(red.ij[: red.n_real, 0] + red.i0, red.ij[: red.n_real, 1] + red.j0)
    assert (fp >= 0).all()
    for p, q in zip(range(red.n_real), fp):
        a = np.sort(red.fam_off[red.fam_ptr[p]: red.fam_ptr[p + 1]])
        b = np.sort(full.fam_off[full.fam_ptr[q]: full.fam_ptr[q + 1]])
        assert np.array_equal(a, b), (red.x[p], a, b)


TWO_HOLES = ('\n[[hole]]\nshape = "circle"\ncenter = [0.45, 0.35]\nradius = 0.2\n'
             '\n[[hole]]\nshape = "circle"\ncenter = [-0.45, -0.35]\nradius = 0.2\n')
# partly clamped left and right edges whose spans are each other's half-turn images, point supports and
# point forces on and off the cut y = 0
SPANS_POINTS = ('\n[[support]]\nedge = "left"\nkind = "clamped"\nfrom = -0.5\nto = 0.8\n'
                '\n[[support]]\nedge = "right"\nkind = "clamped"\nfrom = -0.8\nto = 0.5\n'
                '\n[[support]]\nkind = "point"\nat = [0.3, -0.6]\n\n[[support]]\nkind = "point"\nat = [-0.3, 0.6]\n'
                '\n[[load]]\nkind = "point_force"\nvalue = 2.0\nat = [0.25, 0.0]\n'
                '\n[[load]]\nkind = "point_force"\nvalue = 2.0\nat = [-0.25, 0.0]\n')
BOTH = (("pressure", None, 1.0), ("edge_traction", "top", 5.0), ("edge_traction", "bottom", 5.0))


CLAMPED_LR = (("left", "clamped"), ("right", "clamped"), ("bottom", "simply_supported"), ("top", "simply_supported"))


@pytest.mark.parametrize("text", [
    scene_toml(INCLINED, supports=CLAMPED_LR, loads=BOTH),                   # both blocks
    scene_toml(INCLINED, supports=CLAMPED_LR, loads=BOTH, width=2.1),        # an odd number of cells across
    scene_toml(supports=CLAMPED_LR, loads=BOTH) + TWO_HOLES,                 # two point-symmetric holes
    scene_toml(INCLINED, loads=BOTH) + TWO_HOLES + SPANS_POINTS,             # + spans, point supports/forces
    scene_toml(DIAGONAL, supports=CLAMPED_LR, loads=BOTH),                   # a crack through grid points
], ids=["inclined-clamped", "inclined-odd-nx", "two-holes", "holes-spans-points", "diagonal-through-points"])
def test_half_turn_model(text):
    """The half plate y > 0 under the half-turn: fields, J, K1 and K_I of the whole plate to 1e-8 relative
    (direct solver, both exact to round-off), half the DOFs."""
    sc = load_scene_text(text)
    _families_as_on_whole_plate(sc)
    red, full = _compare(sc, ("point",), tol=1e-8)
    assert np.abs(full.u[:, 1]).max() > 0 and np.abs(full.u[:, 2]).max() > 0   # both blocks excited
    assert red.solve_grid.edge_kinds["bottom"] == "half_turn"
    assert "half-turn" in " ".join(red.notes)


@pytest.mark.parametrize("loads, modes", [
    (TENSION, 1),        # in plane: the rotation (-y, x) is left (the translations are odd)
    (BENDING, 1),        # out of plane: w = 1 is left (w = x, w = y are odd)
])
def test_half_turn_free_plate(loads, modes):
    """An inclined crack in an unsupported plate: the half-turn grid keeps (and removes) only the rigid motions
    that are their own half-turn images; the whole plate's minimum-norm solution is recovered."""
    sc = scene(INCLINED, supports=(), loads=loads)
    _families_as_on_whole_plate(sc)
    red, full = _compare(sc, ("point",), tol=1e-8)
    blk = next(iter(red.blocks.values()))
    assert blk.system.nullspace.shape[1] == modes
    assert next(iter(full.blocks.values())).system.nullspace.shape[1] == 3


def test_half_turn_not_used():
    from pd_implicit.core.grid import build_grid

    # an inclined edge crack from the left edge only: neither a mirror nor the half-turn
    edge = [((-1.5, -0.3), (-0.4, 0.1))]
    assert detect(scene(edge)) == ()
    assert run(scene(edge, loads=(("pressure", None, 1.0),))).symmetry == ()
    # unequal edge moments on top and bottom
    assert detect(scene(INCLINED, loads=(("edge_moment", "top", 1.0), ("edge_moment", "bottom", 2.0)))) == ()
    # an equal edge shear on top and bottom (+x on both) is not its own half-turn image; opposite ones are
    shear = lambda b: (("edge_shear", "top", 1.0), ("edge_shear", "bottom", b))
    assert detect(scene(INCLINED, supports=CLAMPED_LR, loads=shear(1.0))) == ()
    sc = scene(INCLINED, supports=CLAMPED_LR, loads=shear(-1.0))
    assert detect(sc) == detect(sc, build_grid(sc)) == ("point",)
    # different supports left and right
    sup = (("bottom", "simply_supported"), ("top", "simply_supported"), ("left", "clamped"))
    assert detect(scene(INCLINED, supports=sup)) == ()
    # a support span that is not its own half-turn image (the same span on left and right)
    txt = scene_toml(INCLINED, supports=()) + ''.join(
        f'\n[[support]]\nedge = "{e}"\nkind = "clamped"\nfrom = -0.5\nto = 0.8\n' for e in ("left", "right"))
    assert detect(load_scene_text(txt)) == ()
    # an odd number of cells along y (a row of points on the cut)
    assert detect(scene(INCLINED, length=2.1)) == ()
    # a single point support off the centre
    assert detect(load_scene_text(scene_toml(INCLINED) + '\n[[support]]\nkind = "point"\nat = [0.3, 0.2]\n')) == ()
    # where a mirror applies the half-turn is not used (both mirrors imply it)
    assert detect(scene(CENTRAL)) == ("x", "y")


def test_half_turn_bond_mask_checked():
    # two vertical cracks through the point columns x = +-0.05, each the other's half-turn image: the side rule
    # for points on a crack line (bond_cut) is not half-turn invariant, so the whole plate's mask refuses it
    from pd_implicit.core.grid import build_grid

    sc = scene([((0.05, 0.1), (0.05, 0.6)), ((-0.05, -0.6), (-0.05, -0.1))])
    assert detect(sc) == ("point",)                  # geometry alone looks point-symmetric
    assert detect(sc, build_grid(sc)) == ()
    assert run(sc, fracture=False).symmetry == ()


def test_half_turn_can_fail_when_signs_are_wrong(monkeypatch):
    # the comparison is a real test: a wrong sign on theta_x in the cut's layer solves a different problem
    import pd_implicit.core.ghosts as d

    monkeypatch.setattr(d, "HALF_TURN_SIGNS", d.HALF_TURN_SIGNS * np.array([1, 1, 1, -1.0, 1]))
    with pytest.raises(AssertionError):
        _compare(scene(INCLINED), ("point",), tol=1e-8)


def test_half_turn_signs_are_the_mirrors_composed():
    from pd_implicit.core.ghosts import HALF_TURN_SIGNS, SYM_SIGNS_X, SYM_SIGNS_Y

    # u, v, theta_x, theta_y odd, w even under (x, y) -> (-x, -y)
    np.testing.assert_array_equal(HALF_TURN_SIGNS, SYM_SIGNS_X * SYM_SIGNS_Y)
    np.testing.assert_array_equal(HALF_TURN_SIGNS, [-1, -1, 1, -1, -1])


def test_cli_half_turn_summary(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(scene_toml(INCLINED))
    out = {}
    for flag in ([], ["--no-symmetry"]):
        js = tmp_path / f"s{len(flag)}.json"
        assert main(["solve", str(path), "--json", str(js), "-q"] + flag) == 0
        out[len(flag)] = json.loads(js.read_text())
    assert out[0]["symmetry"] == {"planes": [], "half_turn": True, "reduction": "half", "points_solved": 200}
    assert out[1]["symmetry"] == {"planes": [], "half_turn": False, "reduction": "none", "points_solved": 400}
    assert out[0]["dofs"] * 2 == out[1]["dofs"] == 1200
    for a, b in zip(out[0]["fracture"], out[1]["fracture"]):
        np.testing.assert_allclose(a["J"], b["J"], rtol=1e-8)


@pytest.mark.parametrize("planes", [("x", "y"), ("x",), ("y",), ("point",)])
def test_preimages_of_some_rows_are_those_of_the_whole_map(planes):
    # expected value: the whole map (image_points of every element of the reduced grid, inverted), at the same rows;
    # the folding of a few rows must give exactly those indices and elements
    from pd_implicit.core import symmetry as sym
    from pd_implicit.core.grid import build_grid

    sc = scene(CENTRAL, width=2.0, length=1.6)
    whole, reduced = build_grid(sc), build_grid(sc, symmetry=planes)
    pre, el = sym.preimages(whole, reduced)
    rows = np.random.default_rng(3).choice(whole.n_real, 60, replace=False)
    k, e = sym.preimages(whole, reduced, rows)
    assert np.array_equal(k, pre[rows]) and np.array_equal(e, el[rows])
    assert (k >= 0).all()


def test_near_cuts_is_the_distance_test_of_every_point():
    # expected value: the distance from every plate point to every crack segment against the reach (the definition
    # in near_cuts' docstring), without the bounding boxes that near_cuts tests first
    from pd_implicit.core import symmetry as sym
    from pd_implicit.core.grid import grid_layout
    from pd_implicit.geometry import segment_distance

    sc = scene([((-0.5, 0.1), (0.3, -0.2)), ((0.2, 0.5), (0.6, 0.55))])
    layout = grid_layout(sc)
    pts = layout.x[: layout.n_real]
    reach = layout.delta + layout.dx
    naive = np.zeros(layout.n_real, dtype=bool)
    for seg in layout.masking:
        naive |= segment_distance(pts[:, 0], pts[:, 1], seg[0:2], seg[2:4]) <= reach
    assert naive.any() and not naive.all()
    assert np.array_equal(sym.near_cuts(layout), naive)


def test_loads_known_skips_only_the_load_check():
    # a pressure on the left half only: not mirror symmetric about x = 0 by its loads, which detect finds; told that
    # the loads are known to be symmetric (a growth step's previous reduction), the geometric and mask checks still
    # decide: the plane x = 0 is kept, the bond masks of an off-centre crack still refuse it
    from pd_implicit.core.grid import grid_layout

    sc = load_scene_text(scene_toml(CENTRAL).replace('[[load]]\nkind = "pressure"\nvalue = 1.0\n',
                                                     '[[load]]\nkind = "patch_pressure"\nvalue = 1.0\n'
                                                     'region = { shape = "rectangle", min = [-1.0, -1.0], '
                                                     'max = [-0.2, 1.0] }\n'))
    layout = grid_layout(sc)
    assert "x" not in detect(sc, layout=layout)
    assert "x" in detect(sc, layout=layout, loads_known=("x", "y"))
    off = load_scene_text(scene_toml([((-0.5, 0.0), (0.3, 0.0))]))
    assert "x" not in detect(off, layout=grid_layout(off), loads_known=("x", "y"))
