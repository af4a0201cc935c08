"""Holes (issue 15): points inside removed, bonds through a hole cut (a naive reference test against the
kernel), the rim corrected like a free edge, symmetric holes reduced, notches, and the input errors.

Expected values: counts of grid cells inside a circle computed here independently; the bond test compared
with a dense sampling of each bond's segment; a free edge's surface factors (the same plate cut by an
outline instead of a hole) as the rim's reference."""
from __future__ import annotations


import numpy as np
import pytest

from pd_implicit.core.grid import build_grid
from pd_implicit.core.system import discretize
from pd_implicit.errors import SceneError
from pd_implicit.pipeline import run
from pd_implicit.scene import load_scene_text

BASE = """
[plate]
width = 2.0
length = 2.0
thickness = 0.2
[material]
E = 1.0
nu = 0.3
[discretization]
spacing = 0.1
{holes}
[[support]]
edge = "bottom"
kind = "simply_supported"
[[support]]
edge = "top"
kind = "simply_supported"
[[load]]
kind = "pressure"
value = 1.0
[solver]
method = "direct"
rtol = 1e-10
"""


def scene(holes: str = "", **kw):
    return load_scene_text(BASE.format(holes=holes), **kw)


CIRCLE = '[[hole]]\nshape = "circle"\ncenter = [0.0, 0.0]\nradius = 0.35\n'


def test_points_inside_are_removed():
    g = build_grid(scene(CIRCLE))
    c = (np.arange(20) + 0.5) * 0.1 - 1.0
    X, Y = np.meshgrid(c, c)
    inside = np.hypot(X, Y) < 0.35                      # counted here, independently
    assert g.n_real == 400 - inside.sum()
    assert np.all(np.hypot(g.points[:, 0], g.points[:, 1]) >= 0.35)
    assert (g.cell >= 0).sum() == g.n_real and (g.cell[inside.ravel()] == -1).all()


def _naive_through(p, q, cx, cy, r, samples=2001):
    t = np.linspace(0.0, 1.0, samples)[1:-1]
    x, y = p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])
    return bool((np.hypot(x - cx, y - cy) < r * (1 - 1e-6)).any())


def test_bonds_through_the_hole_are_cut_and_only_those():
    # off-centre hole so that no bond is tangent to round-off
    sc = scene('[[hole]]\nshape = "circle"\ncenter = [0.013, -0.021]\nradius = 0.33\n')
    g = build_grid(sc)
    full = build_grid(scene())
    x = g.points
    present = {(int(a), int(b)) for a in range(g.n_real)
               for b in g.fam_j[g.fam_ptr[a]:g.fam_ptr[a + 1]] if b < g.n_real}
    # every bond of the hole-free plate between two kept points: present iff its segment misses the hole
    kept = {tuple(np.round(p, 9)): k for k, p in enumerate(x)}
    checked = 0
    for a in range(full.n_real):
        ka = kept.get(tuple(np.round(full.points[a], 9)))
        if ka is None:
            continue
        for b in full.fam_j[full.fam_ptr[a]:full.fam_ptr[a + 1]]:
            if b >= full.n_real:
                continue
            kb = kept.get(tuple(np.round(full.points[b], 9)))
            if kb is None:
                continue
            cut = _naive_through(full.points[a], full.points[b], 0.013, -0.021, 0.33)
            assert ((ka, kb) in present) == (not cut)
            checked += 1
    assert checked > 10000


def test_rim_is_surface_corrected_like_a_free_edge():
    # a square hole whose sides lie between point columns has a rim that is exactly a free edge: the
    # points along its side see the same family as points along a free outline edge of a plate, so their
    # correction factors match (here: the hole's right side against the plate's left outline edge)
    hole = '[[hole]]\nshape = "polygon"\nvertices = [[-0.5, -0.5], [0.0, -0.5], [0.0, 0.5], [-0.5, 0.5]]\n'
    sc = load_scene_text(BASE.format(holes=hole))
    m = discretize(sc, symmetry=False)
    g = m.grid
    k_rim = int(np.argmin(np.hypot(g.points[:, 0] - 0.05, g.points[:, 1] - 0.05)))
    k_edge = int(np.argmin(np.hypot(g.points[:, 0] + 0.95, g.points[:, 1] - 0.05)))
    assert g.family_size()[k_rim] == g.family_size()[k_edge] < g.family_size().max()
    np.testing.assert_allclose(m.factors[k_rim], m.factors[k_edge], rtol=1e-12)


def test_symmetric_holes_are_reduced_and_give_the_whole_plate_answer():
    two = (CIRCLE.replace("[0.0, 0.0]", "[-0.5, 0.0]").replace("0.35", "0.2")
           + CIRCLE.replace("[0.0, 0.0]", "[0.5, 0.0]").replace("0.35", "0.2"))
    sc = scene(two)
    r = run(sc)
    assert r.symmetry == ("x", "y")
    whole = run(sc, symmetry=False)
    np.testing.assert_allclose(r.u, whole.u, rtol=0, atol=1e-9 * np.abs(whole.u).max())
    one = CIRCLE.replace("[0.0, 0.0]", "[0.5, 0.0]").replace("0.35", "0.2")
    assert run(scene(one)).symmetry == ("y",)            # one hole off the axis: only y = 0 is a mirror


def test_a_notch_crossing_the_edge_and_a_crack_from_the_rim():
    notch = '[[hole]]\nshape = "circle"\ncenter = [-1.0, 0.0]\nradius = 0.3\n'
    crack = '[[crack]]\nstart = [-0.75, 0.0]\nend = [-0.4, 0.0]\n'
    r = run(scene(notch + crack))
    assert r.converged and r.grid.n_real < 400 and len(r.fracture) == 1
    tip = r.fracture[0]
    assert tip["tip"][0] == pytest.approx(-0.4) and tip["K1_mean"] > 0


@pytest.mark.parametrize("holes, field", [
    ('[[hole]]\nshape = "circle"\ncenter = [0.0, 0.0]\nradius = 5.0\n', "hole[0]"),               # covers it
    ('[[hole]]\nshape = "circle"\ncenter = [0.0, 5.0]\nradius = 1.0\n', "hole[0]"),               # misses it
    ('[[hole]]\nshape = "polygon"\nvertices = [[-2, -0.05], [2, -0.05], [2, 0.05], [-2, 0.05]]\n', "hole[0]"),  # cuts it in two
    ('[[hole]]\nshape = "ellipse"\ncenter = [0.0, -1.0]\nsemi_axes = [3.0, 0.3]\n', "hole[0]"),   # takes the support
    ('[[hole]]\nshape = "circle"\ncenter = [0.0, 0.0]\nradius = -1.0\n', "hole[0].radius"),
    ('[[hole]]\nshape = "polygon"\nvertices = [[0, 0], [1, 1], [1, 0], [0, 1]]\n', "hole[0].vertices"),  # crosses itself
    ('[[hole]]\nshape = "square"\n', "hole[0].shape"),
    ('[[hole]]\nshape = "circle"\ncenter = [0.0, 0.0]\nradius = 0.1\nangle = 3.0\n', "hole[0].angle"),
])
def test_bad_holes_are_input_errors_naming_the_hole(holes, field):
    with pytest.raises(SceneError) as e:
        discretize(scene(holes))
    assert e.value.field == field, str(e.value)
