"""Load vectors (pd_implicit.core.loads): each load's resultant and where it acts.

Expected values: the resultant of a uniform load is its intensity times the area or edge length it acts on
(statics), with the sign conventions of the README ("Units and sign conventions")."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import PRESSURE_SS
from pd_implicit.core.grid import build_grid
from pd_implicit.core.loads import edge_points, load_vector
from pd_implicit.scene import load_scene_text

# 2 x 2 plate, h = 0.5, dx = 0.2 (10 x 10 points), simply supported top and bottom
BASE = PRESSURE_SS


def _scene(loads: str, supports: str | None = None):
    text = BASE.split("[[load]]")[0] + loads
    if supports is not None:
        text = text.split("[[support]]")[0] + supports + "\n" + loads
    return load_scene_text(text)


def test_pressure_resultant_is_p_times_area():
    sc = _scene('[[load]]\nkind = "pressure"\nvalue = 2.5\n')
    g = build_grid(sc)
    f = load_vector(sc, g, "out_of_plane").reshape(-1, 3)
    assert f[:, 0].sum() == pytest.approx(2.5 * 2.0 * 2.0, rel=1e-12)    # p W L
    assert np.all(f[:, 0] == f[0, 0]) and not f[:, 1:].any()            # uniform, no moments


@pytest.mark.parametrize("edge, comp, sign", [("top", 1, -1.0), ("bottom", 1, +1.0), ("right", 2, +1.0),
                                              ("left", 2, -1.0)])
def test_edge_moment_resultant_and_sign(edge, comp, sign):
    # M per unit length on a 2-long edge: total moment 2 M on theta_x (top/bottom) or theta_y (left/right),
    # signed so that a positive M sags the plate like a positive pressure (README)
    sc = _scene(f'[[load]]\nkind = "edge_moment"\nedge = "{edge}"\nvalue = 3.0\n')
    g = build_grid(sc)
    f = load_vector(sc, g, "out_of_plane").reshape(-1, 3)
    rows = edge_points(g, edge)
    assert len(rows) == 10
    assert f[rows, comp].sum() == pytest.approx(sign * 3.0 * 2.0, rel=1e-12)
    others = np.ones(len(f), dtype=bool)
    others[rows] = False
    assert not f[others].any() and not f[:, 0].any()


@pytest.mark.parametrize("edge, comp, sign", [("top", 1, 1.0), ("bottom", 1, -1.0), ("right", 0, 1.0),
                                              ("left", 0, -1.0)])
def test_edge_traction_resultant_is_outward_s_h_length(edge, comp, sign):
    supports = ('[[support]]\nedge = "left"\nkind = "clamped"\n')
    sc = _scene(f'[[load]]\nkind = "edge_traction"\nedge = "{edge}"\nvalue = 4.0\n', supports)
    g = build_grid(sc)
    f = load_vector(sc, g, "in_plane").reshape(-1, 2)
    assert f[edge_points(g, edge), comp].sum() == pytest.approx(sign * 4.0 * 0.5 * 2.0, rel=1e-12)  # s h L
    assert not load_vector(sc, g, "out_of_plane").any()        # tractions excite only the in-plane block


def test_a_mirror_plane_carries_no_edge_load():
    # the half model (plane x = 0 as its left edge) keeps the right edge's moment and drops nothing else:
    # the whole plate's moments on left and right are mirror images
    sc = _scene('[[load]]\nkind = "edge_moment"\nedge = "left"\nvalue = 1.0\n'
                '[[load]]\nkind = "edge_moment"\nedge = "right"\nvalue = 1.0\n'
                '[[load]]\nkind = "pressure"\nvalue = 1.0\n',
                '[[support]]\nedge = "left"\nkind = "simply_supported"\n'
                '[[support]]\nedge = "right"\nkind = "simply_supported"\n')
    full, half = build_grid(sc), build_grid(sc, symmetry=("x",))
    ff = load_vector(sc, full, "out_of_plane").reshape(-1, 3)
    fh = load_vector(sc, half, "out_of_plane").reshape(-1, 3)
    assert fh[:, 2].sum() == pytest.approx(1.0 * 2.0) and ff[:, 2].sum() == pytest.approx(0.0, abs=1e-12)
    assert fh[:, 0].sum() == pytest.approx(0.5 * ff[:, 0].sum())          # half the pressure
