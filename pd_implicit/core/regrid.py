"""A grid rebuilt only near the segments that changed (crack growth, docs/growth.md "Cost of a step").

A growth step's scene is the previous one with other crack segments: the points, the boundary map, the offsets and
every family farther than a horizon from a changed segment are those of the previous grid.  :func:`regrid_cracks`
copies them and rebuilds, with the same cut tests as :func:`pd_implicit.core.grid.build_grid` (the families' cut
test is per bond and per segment, an "or" over the segments), the families of the points near a segment that was
added or removed: the arrays are :func:`build_grid`'s bit for bit (``tests/core/test_regrid.py``).
"""
from __future__ import annotations

from dataclasses import replace

import numba as nb
import numpy as np

from ..geometry import encode_regions, segment_distance
from ..scene import Scene
from .grid import REDUCTION_KINDS, Grid, bond_cut, crack_tolerance, horizon_offsets, mirrored_cracks, mirrored_holes
from .grid import _through_regions

#: a point whose distance to a changed segment is below ``delta + MARGIN_SPACINGS dx`` gets its family rebuilt (a
#: bond is at most a horizon long; the margin covers the cut test's tolerance many times over)
MARGIN_SPACINGS = 2.0


@nb.njit(cache=True)
def _families_of(pts, ii, jj, x, lookup, i_lo, j_lo, odi, odj, cracks, tol, codes, par, vptr, verts):
    """:func:`pd_implicit.core.grid._families` for the points ``pts`` only: (ptr over pts, fam_j, fam_off, broken)."""
    n = pts.shape[0]
    no = odi.shape[0]
    ni, nj = lookup.shape[1], lookup.shape[0]
    ptr = np.zeros(n + 1, dtype=np.int64)
    n_broken = np.zeros(n, dtype=np.int64)
    for k in range(n):
        p = pts[k]
        c = 0
        nbk = 0
        for o in range(no):
            gi = ii[p] + odi[o] - i_lo
            gj = jj[p] + odj[o] - j_lo
            if gi < 0 or gj < 0 or gi >= ni or gj >= nj:
                continue
            q = lookup[gj, gi]
            if q < 0:
                continue
            cut = cracks.shape[0] > 0 and bond_cut(x[p, 0], x[p, 1], x[q, 0], x[q, 1], cracks, tol)
            if not cut and codes is not None:
                cut = _through_regions(x[p, 0], x[p, 1], x[q, 0], x[q, 1], codes, par, vptr, verts)
            if cut:
                nbk += 1
                continue
            c += 1
        ptr[k + 1] = ptr[k] + c
        n_broken[k] = nbk
    fam_j = np.empty(ptr[n], dtype=np.int32)
    fam_off = np.empty(ptr[n], dtype=np.int16)
    for k in range(n):
        p = pts[k]
        b = ptr[k]
        for o in range(no):
            gi = ii[p] + odi[o] - i_lo
            gj = jj[p] + odj[o] - j_lo
            if gi < 0 or gj < 0 or gi >= ni or gj >= nj:
                continue
            q = lookup[gj, gi]
            if q < 0:
                continue
            cut = n_broken[k] > 0 and cracks.shape[0] > 0 and bond_cut(x[p, 0], x[p, 1], x[q, 0], x[q, 1], cracks, tol)
            if n_broken[k] > 0 and not cut and codes is not None:
                cut = _through_regions(x[p, 0], x[p, 1], x[q, 0], x[q, 1], codes, par, vptr, verts)
            if cut:
                continue
            fam_j[b] = q
            fam_off[b] = o
            b += 1
    return ptr, fam_j, fam_off, n_broken


def _splice(old_ptr, old_j, old_off, pts, sub_ptr, sub_j, sub_off):
    """The families of ``old`` with the rows ``pts`` (sorted) replaced by the rows of ``sub``: the unchanged runs of
    rows are copied as whole slices (one pass over the arrays)."""
    n = old_ptr.shape[0] - 1
    lengths = np.diff(old_ptr)
    lengths[pts] = np.diff(sub_ptr)
    ptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(lengths, out=ptr[1:])
    pieces_j, pieces_off = [], []
    start = 0                                # the first row of the current unchanged run
    for k, p in enumerate(pts):
        if p > start:
            pieces_j.append(old_j[old_ptr[start]:old_ptr[p]])
            pieces_off.append(old_off[old_ptr[start]:old_ptr[p]])
        pieces_j.append(sub_j[sub_ptr[k]:sub_ptr[k + 1]])
        pieces_off.append(sub_off[sub_ptr[k]:sub_ptr[k + 1]])
        start = p + 1
    pieces_j.append(old_j[old_ptr[start]:old_ptr[n]])
    pieces_off.append(old_off[old_ptr[start]:old_ptr[n]])
    return ptr, np.concatenate(pieces_j), np.concatenate(pieces_off)


def _changed_rows(old: np.ndarray, new: np.ndarray) -> np.ndarray:
    """Rows of the masking segments (n, 6) in one of the two arrays and not in the other (exact comparison)."""
    a = {tuple(r) for r in np.asarray(old, dtype=float).reshape(-1, 6)}
    b = {tuple(r) for r in np.asarray(new, dtype=float).reshape(-1, 6)}
    return np.array(sorted(a ^ b), dtype=float).reshape(-1, 6)


def regrid_cracks(prev: Grid, scene: Scene) -> Grid:
    """The grid :func:`build_grid(scene, symmetry=prev.symmetry) <pd_implicit.core.grid.build_grid>` would build,
    from ``prev``, that grid of a scene that differs from ``scene`` in its cracks only (the caller's promise: a
    growth step; spacing, horizon, plate, holes, supports the same).  Families are rebuilt within a horizon and
    :data:`MARGIN_SPACINGS` of every segment added or removed (as the bonds see them: clipped and mirrored into the
    fictitious layers), copied elsewhere."""
    dx, delta = prev.dx, prev.delta
    if scene.discretization.spacing != dx or (scene.nx, scene.ny) != (prev.nx + prev.i0, prev.ny + prev.j0):
        raise ValueError("regrid_cracks: the scene is not on the previous grid's plate")
    W, L = scene.plate.width, scene.plate.length
    kinds = prev.edge_kinds
    depth = scene.discretization.layer_depth
    layers = {e: (depth if kinds[e] in ("simply_supported", "clamped") + REDUCTION_KINDS else 0) for e in kinds}
    box = (-W / 2 + prev.i0 * dx, -W / 2 + (prev.i0 + prev.nx) * dx, -L / 2 + prev.j0 * dx,
           -L / 2 + (prev.j0 + prev.ny) * dx)
    cracks = np.array([[c.start[0], c.start[1], c.end[0], c.end[1]] for c in scene.cracks],
                      dtype=float).reshape(-1, 4)
    half_turn = kinds["bottom"] == "half_turn"
    masking = mirrored_cracks(cracks, box, {e: layers[e] > 0 for e in layers}, half_turn=half_turn)
    changed = _changed_rows(prev.mask_cracks if prev.mask_cracks is not None else np.zeros((0, 6)), masking)
    if not changed.shape[0]:
        return replace(prev, cracks=cracks, mask_cracks=masking)
    x = prev.x
    near = np.zeros(x.shape[0], dtype=bool)
    reach = delta + MARGIN_SPACINGS * dx
    for s in changed:                        # a box test first, the distance on the points inside the box
        box_s = ((x[:, 0] >= min(s[0], s[2]) - reach) & (x[:, 0] <= max(s[0], s[2]) + reach)
                 & (x[:, 1] >= min(s[1], s[3]) - reach) & (x[:, 1] <= max(s[1], s[3]) + reach))
        c = np.flatnonzero(box_s)
        near[c[segment_distance(x[c, 0], x[c, 1], s[0:2], s[2:4]) <= reach]] = True
    pts = np.flatnonzero(near).astype(np.int64)
    ii, jj = prev.ij[:, 0].copy(), prev.ij[:, 1].copy()
    i_lo, j_lo = -layers["left"], -layers["bottom"]
    lookup = -np.ones((prev.ny + layers["top"] + layers["bottom"], prev.nx + layers["left"] + layers["right"]),
                      dtype=np.int64)
    lookup[jj - j_lo, ii - i_lo] = np.arange(ii.size)
    odi, odj, _rho = horizon_offsets(scene.discretization.horizon)
    holes = prev.holes
    codes, par, vptr, verts = encode_regions(mirrored_holes(holes, box, {e: layers[e] > 0 for e in layers},
                                                            half_turn=half_turn))
    sub_ptr, sub_j, sub_off, sub_broken = _families_of(
        pts, ii, jj, x, lookup, i_lo, j_lo, odi, odj, masking, crack_tolerance(W, L),
        codes if codes.shape[0] else None, par, vptr, verts)
    fam_ptr, fam_j, fam_off = _splice(prev.fam_ptr, prev.fam_j, prev.fam_off, pts, sub_ptr, sub_j, sub_off)
    n_broken = prev.n_broken.copy()
    n_broken[pts] = sub_broken
    return replace(prev, fam_ptr=fam_ptr, fam_j=fam_j, fam_off=fam_off, n_broken=n_broken, cracks=cracks,
                   mask_cracks=masking)
