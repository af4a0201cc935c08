"""Local loads and partial / point supports (issue 15): resultants and first moments of every new load
kind on the grid, the parts of edges that ``from``/``to`` select, point supports holding w = 0, the
"is the plate held?" rule for them, and the input errors.

Expected values: closed-form resultants (area x pressure, force x position, length x line load) computed here."""
from __future__ import annotations

import math

import numpy as np
import pytest

from pd_implicit.core.grid import build_grid
from pd_implicit.core.loads import load_vector
from pd_implicit.core.system import block_system, discretize
from pd_implicit.errors import SceneError
from pd_implicit.pipeline import run
from pd_implicit.scene import holds, load_scene_text

HEAD = """
[plate]
width = 2.0
length = 2.0
thickness = 0.2
[material]
E = 1.0
nu = 0.3
[discretization]
spacing = 0.1
"""
SS_TB = '[[support]]\nedge = "bottom"\nkind = "simply_supported"\n[[support]]\nedge = "top"\nkind = "simply_supported"\n'
SOLVER = '[solver]\nmethod = "direct"\nrtol = 1e-10\n'


def scene(body: str, supports: str = SS_TB):
    return load_scene_text(HEAD + supports + body + SOLVER)


def f_of(sc, block="out_of_plane"):
    g = build_grid(sc)
    return g, load_vector(sc, g, block).reshape(g.n_real, -1)


def test_patch_pressure_resultants():
    # a rectangle on cell boundaries: exactly its area; a circle: pi r^2 to the 8 x 8 sampling's O(dx / 8)
    g, f = f_of(scene('[[load]]\nkind = "patch_pressure"\nvalue = 2.0\n'
                      'region = { shape = "rectangle", min = [-0.3, -0.2], max = [0.5, 0.4] }\n'))
    assert f[:, 0].sum() == pytest.approx(2.0 * 0.8 * 0.6, rel=1e-12)
    assert (f[:, 0] * g.points[:, 0]).sum() / f[:, 0].sum() == pytest.approx(0.1, abs=1e-12)   # its centroid
    g, f = f_of(scene('[[load]]\nkind = "patch_pressure"\nvalue = 1.0\n'
                      'region = { shape = "circle", center = [0.03, 0.0], radius = 0.4 }\n'))
    assert f[:, 0].sum() == pytest.approx(math.pi * 0.16, rel=0.01)


def test_point_force_keeps_its_total_and_its_place():
    for at in ([0.123, -0.377], [0.0, 0.0], [-0.97, 0.5]):        # between points, on a node corner, near an edge
        g, f = f_of(scene(f'[[load]]\nkind = "point_force"\nvalue = 3.0\nat = {at}\n'))
        w = f[:, 0]
        assert w.sum() == pytest.approx(3.0, rel=1e-12) and (w >= 0).all() and np.count_nonzero(w) <= 4
        if abs(at[0]) < 0.95:    # away from the edge the bilinear weights reproduce the place exactly
            np.testing.assert_allclose((w[:, None] * g.points).sum(axis=0) / 3.0, at, atol=1e-12)


def test_edge_loads_on_part_of_an_edge():
    # from/to: each edge point's share of its cell side in [from, to]; the resultant is exact
    g, f = f_of(scene('[[load]]\nkind = "edge_force"\nedge = "left"\nvalue = 2.0\nfrom = -0.33\nto = 0.41\n'))
    assert f[:, 0].sum() == pytest.approx(2.0 * 0.74, rel=1e-12)
    assert (f[g.points[:, 0] > -0.9, 0] == 0).all()
    sc = scene('[[load]]\nkind = "edge_shear"\nedge = "top"\nvalue = 1.5\nfrom = 0.0\n'
               '[[load]]\nkind = "edge_shear"\nedge = "right"\nvalue = 1.0\n',
               supports='[[support]]\nedge = "left"\nkind = "clamped"\n')
    g, f = f_of(sc, "in_plane")
    assert f[:, 0].sum() == pytest.approx(1.5 * 0.2 * 1.0, rel=1e-12)     # t h along +x on the top, x in [0, 1]
    assert f[:, 1].sum() == pytest.approx(1.0 * 0.2 * 2.0, rel=1e-12)     # along +y on the right
    assert sc.blocks == ("in_plane",)


def test_partial_support_layer_only_along_its_part():
    sc = scene('[[load]]\nkind = "pressure"\nvalue = 1.0\n',
               supports='[[support]]\nedge = "bottom"\nkind = "simply_supported"\nfrom = -0.5\nto = 0.5\n'
                        '[[support]]\nedge = "top"\nkind = "simply_supported"\n')
    g = build_grid(sc)
    ghosts = g.x[g.n_real:]
    below = ghosts[ghosts[:, 1] < -1.0]
    assert len(below) and np.all(np.abs(below[:, 0]) <= 0.5)
    assert len(ghosts[ghosts[:, 1] > 1.0]) == 20 * 3            # the whole top layer (3 rows at horizon 3.015)
    r = run(sc)
    assert r.converged and r.symmetry == ("x",)                # the supported part is symmetric about x = 0
    # against the whole bottom edge supported: the unsupported ends of the bottom row deflect several times
    # more, its supported middle about as much (the first row lies dx/2 from the support line)
    whole = run(scene('[[load]]\nkind = "pressure"\nvalue = 1.0\n'))
    bottom = np.flatnonzero(r.grid.ij[: r.grid.n_real, 1] == 0)
    xb = r.grid.points[bottom, 0]
    w, w0 = r.u[bottom, 2], whole.u[bottom, 2]
    ends, mid = np.abs(xb) > 0.9, np.abs(xb) < 0.3
    assert w[ends].min() > 3 * w0[ends].max()
    assert w[mid].max() < 1.5 * w0[mid].max()


def test_point_supports_hold_w_at_zero():
    corners = "".join(f'[[support]]\nkind = "point"\nat = [{x}, {y}]\n' for x, y in ((-0.95, -0.95), (0.95, -0.95),
                                                                                    (0.95, 0.95), (-0.95, 0.95)))
    sc = scene('[[load]]\nkind = "point_force"\nvalue = 1.0\nat = [0.0, 0.0]\n', supports=corners)
    r = run(sc)
    assert r.converged and r.symmetry == ("x", "y")
    g = r.grid
    for x, y in ((-0.95, -0.95), (0.95, 0.95)):
        k = int(np.argmin(np.hypot(g.points[:, 0] - x, g.points[:, 1] - y)))
        assert r.u[k, 2] == 0.0
    assert r.u[:, 2].max() > 0                                   # the force pushes the middle up (+z)
    whole = run(sc, symmetry=False)
    np.testing.assert_allclose(r.u, whole.u, rtol=0, atol=1e-9 * np.abs(whole.u).max())


def test_holds_rule_for_points_and_parts():
    # normalised coordinates: one simply supported edge plus a point off its line holds; three points on a line
    # do not; a support touched at one place only (a zero-length part) is a point on that line
    assert holds("out_of_plane", {"bottom": "simply_supported"}, [(0.0, 0.5)])
    assert not holds("out_of_plane", {}, [(-0.5, 0.0), (0.0, 0.0), (0.5, 0.0)])
    assert holds("out_of_plane", {}, [(-0.5, 0.0), (0.0, 0.0), (0.5, 0.1)])
    assert not holds("out_of_plane", {"bottom": ("simply_supported", (0.1, 0.1))}, [(0.0, -1.0)])
    with pytest.raises(SceneError) as e:
        scene('[[load]]\nkind = "pressure"\nvalue = 1.0\n', supports='[[support]]\nkind = "point"\nat = [0.0, 0.0]\n')
    assert e.value.field == "support"


def test_unsupported_plate_needs_balanced_local_loads():
    # two equal upward forces and a downward one of twice the size at their midpoint: no net force or moment
    ok = ('[[load]]\nkind = "point_force"\nvalue = 1.0\nat = [-0.5, 0.05]\n'
          '[[load]]\nkind = "point_force"\nvalue = 1.0\nat = [0.5, 0.05]\n'
          '[[load]]\nkind = "point_force"\nvalue = -2.0\nat = [0.0, 0.05]\n')
    r = run(scene(ok, supports=""))
    assert r.converged and np.isfinite(r.u).all()
    with pytest.raises(SceneError) as e:
        discretize_and_build(scene('[[load]]\nkind = "point_force"\nvalue = 1.0\nat = [0.0, 0.0]\n', supports=""))
    assert e.value.field == "load"


def discretize_and_build(sc):
    return block_system(discretize(sc), "out_of_plane")


@pytest.mark.parametrize("body, field", [
    ('[[load]]\nkind = "point_force"\nvalue = 1.0\nat = [3.0, 0.0]\n', "load[0].at"),
    ('[[load]]\nkind = "point_force"\nvalue = 1.0\n', "load[0].at"),
    ('[[load]]\nkind = "patch_pressure"\nvalue = 1.0\n', "load[0].region"),
    ('[[load]]\nkind = "patch_pressure"\nvalue = 1.0\nregion = { shape = "circle", center = [5.0, 0.0], radius = 1.0 }\n',
     "load[0].region"),
    ('[[load]]\nkind = "patch_pressure"\nvalue = 1.0\nregion = { shape = "rectangle", min = [0.0, 0.0], max = [-1.0, 1.0] }\n',
     "load[0].region.max"),
    ('[[load]]\nkind = "edge_force"\nedge = "top"\nvalue = 1.0\nfrom = 0.5\nto = 0.2\n', "load[0].to"),
    ('[[load]]\nkind = "edge_force"\nedge = "top"\nvalue = 1.0\nfrom = 2.0\nto = 3.0\n', "load[0]"),
    ('[[load]]\nkind = "pressure"\nvalue = 1.0\nfrom = 0.0\n', "load[0].from"),
    ('[[load]]\nkind = "patch_pressure"\nvalue = 1.0\nedge = "top"\nregion = { shape = "circle", center = [0.0, 0.0], radius = 0.1 }\n',
     "load[0].edge"),
    ('[[hole]]\nshape = "circle"\ncenter = [0.0, 0.0]\nradius = 0.3\n'
     '[[load]]\nkind = "point_force"\nvalue = 1.0\nat = [0.1, 0.0]\n', "load[0].at"),
])
def test_bad_local_loads_name_the_field(body, field):
    with pytest.raises(SceneError) as e:
        scene(body)
    assert e.value.field == field, str(e.value)


@pytest.mark.parametrize("supports, field", [
    ('[[support]]\nkind = "point"\nedge = "top"\nat = [0.0, 0.0]\n', "support[0].edge"),
    ('[[support]]\nkind = "point"\n', "support[0].at"),
    ('[[support]]\nedge = "top"\nkind = "simply_supported"\nat = [0.0, 0.0]\n', "support[0].at"),
    ('[[support]]\nedge = "top"\nkind = "free"\nfrom = 0.0\n', "support[0].from"),
    ('[[support]]\nedge = "top"\nkind = "clamped"\nfrom = 0.3\nto = 0.3\n', "support[0].to"),
])
def test_bad_supports_name_the_field(supports, field):
    with pytest.raises(SceneError) as e:
        scene('[[load]]\nkind = "pressure"\nvalue = 1.0\n', supports=supports)
    assert e.value.field == field, str(e.value)
