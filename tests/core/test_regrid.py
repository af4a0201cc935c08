"""core.regrid: a grid rebuilt near the changed segments only is build_grid's, bit for bit (crack growth steps)."""
from __future__ import annotations

from dataclasses import fields, replace

import numpy as np
import pytest

from pd_implicit import gallery
from pd_implicit.core.grid import build_grid
from pd_implicit.core.regrid import regrid_cracks
from pd_implicit.scene import Crack, load_scene_text


def _same(a, b):
    for f in fields(a):
        va, vb = getattr(a, f.name), getattr(b, f.name)
        if isinstance(va, np.ndarray) or isinstance(vb, np.ndarray):
            assert va.dtype == vb.dtype and np.array_equal(va, vb), f.name
        else:
            assert va == vb, f.name


def _centre(dx=2.0 / 40):
    return load_scene_text(gallery.central_crack(spacing=dx, domains=[(2, 4)]))


@pytest.mark.parametrize("symmetry", [(), ("x", "y")])
def test_longer_crack_same_grid_as_a_rebuild(symmetry):
    # the bench's step: the crack replaced by one two spacings longer at each end (a removed and an added segment)
    s0 = _centre()
    dx = s0.discretization.spacing
    c = s0.cracks[0]
    s1 = replace(s0, cracks=(Crack((c.start[0] - 2 * dx, c.start[1]), (c.end[0] + 2 * dx, c.end[1])),))
    g0 = build_grid(s0, symmetry=symmetry)
    g1 = regrid_cracks(g0, s1)
    _same(g1, build_grid(s1, symmetry=symmetry))
    assert g1.n_bonds < g0.n_bonds


def test_kinked_segments_and_a_hole_same_grid_as_a_rebuild():
    # polyline growth from an inclined crack (half-turn grid) and from a hole's rim (mirror grid): new segments added
    s0 = load_scene_text(gallery.inclined_tension_crack(spacing=0.25 / 6, half_crack=0.25, width=2.5,
                                                        domains=[(2, 4)]))
    (a, b), = [(c.start, c.end) for c in s0.cracks]
    s1 = replace(s0, cracks=s0.cracks + (Crack(b, (b[0] + 0.1, b[1] - 0.01)), Crack(a, (a[0] - 0.1, a[1] + 0.01))))
    g0 = build_grid(s0, symmetry=("point",))
    _same(regrid_cracks(g0, s1), build_grid(s1, symmetry=("point",)))
    h0 = load_scene_text(gallery.bowie_plate(spacing=0.2, crack_length=0.5, width=10.0, cracks=1, domains=[(2, 4)]))
    tip = h0.cracks[0].end
    h1 = replace(h0, cracks=h0.cracks + (Crack(tip, (tip[0] + 0.5, tip[1])),))
    for sym in ((), ("y",)):
        _same(regrid_cracks(build_grid(h0, symmetry=sym), h1), build_grid(h1, symmetry=sym))


def test_unchanged_cracks_keep_the_families_and_other_plates_are_refused():
    s0 = _centre()
    g0 = build_grid(s0)
    g1 = regrid_cracks(g0, s0)
    assert g1.fam_j is g0.fam_j
    with pytest.raises(ValueError):
        regrid_cracks(g0, _centre(dx=2.0 / 20))
