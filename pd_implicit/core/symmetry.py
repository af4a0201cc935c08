"""Mirror and half-turn symmetry: detect it, solve the half or quarter plate, expand the solution to the whole plate.

A scene is symmetric about x = 0 when the supports of the left and right edges are the same (kind and
supported part), the supported parts of the top and bottom edges and the point supports map onto
themselves, the sets of crack segments and of holes map onto themselves, and (checked on the whole plate's
grid) the bond mask and every block's load vector are their own mirror images.  Likewise about y = 0.  The reduced grid keeps
the half x > 0 (and/or y > 0) and puts a fictitious layer beyond the plane that mirrors the solution
(``grid.SYM_SIGNS_X``/``_Y``) through the same boundary map ``u_all = P u_free`` as every
support.  Because every plate point of the reduced grid sees exactly the family it has in the whole
plate, and the whole plate's energy is twice the reduced one for a symmetric field, the reduced
problem is the same discrete problem: the expanded solution equals the full solution to round-off.

An unsupported plate is reduced too: the rigid motions that are not their own mirror images are held by
the planes, the others (none in plane about both planes, w = 1 out of plane) are pinned and projected out
on the reduced grid as on the whole plate (``core.modes.rigid_modes``); the whole plate's minimum-norm
solution is symmetric, so the two agree.  Not reduced: odd numbers of cells across a plane (the plane would
pass through a column of points).

Half-turn (point symmetry, marker ``"point"`` = ``grid.HALF_TURN``): a scene unchanged by (x, y) -> (-x, -y)
about the plate's centre -- opposite edges with the same support kind and supported parts that are each other's
images (``from``/``to`` -> ``-to``/``-from``), the loads of opposite edges equal (spans reversed likewise; an
edge shear with the opposite value, since it acts along +x on both top and bottom), point supports, cracks and
holes mapping onto themselves, and on the whole plate's grid a half-turn-invariant bond mask
(:func:`mask_point_symmetric`) and load vectors -- is solved on the half y > 0 (an even number of cells along
y).  The cut y = 0 is an edge of kind ``"half_turn"`` whose layer holds at (x, -y') the image of the plate
point (-x, y') with ``grid.HALF_TURN_SIGNS`` (= ``SYM_SIGNS_X * SYM_SIGNS_Y``: u, v, theta_x, theta_y odd, w
even).  It is used only when no mirror plane applies: a scene with one mirror and the half-turn has the other
mirror too (and the quarter model is smaller), so the two are never combined.  An unsupported plate keeps the
rigid motions that are their own half-turn images (the rotation in plane, w = 1 out of plane).
"""
from __future__ import annotations

import numba as nb
import numpy as np

from ..scene import LOAD_BLOCK, Scene
from .grid import BLOCK_COMPONENTS, HALF_TURN, HALF_TURN_SIGNS, SYM_SIGNS_X, SYM_SIGNS_Y, Grid

_TOL = 1e-9


def _same_segment(a, b, scale) -> bool:
    (p0, p1), (q0, q1) = a, b
    d1 = max(np.hypot(*np.subtract(p0, q0)), np.hypot(*np.subtract(p1, q1)))
    d2 = max(np.hypot(*np.subtract(p0, q1)), np.hypot(*np.subtract(p1, q0)))
    return min(d1, d2) <= _TOL * scale


def _flips(axis: str):
    """Coordinate signs of the map: mirror about x = 0 ("x"), about y = 0 ("y"), half-turn (``HALF_TURN``)."""
    return {"x": (-1.0, 1.0), "y": (1.0, -1.0), HALF_TURN: (-1.0, -1.0)}[axis]


def _signs(axis: str) -> np.ndarray:
    return {"x": SYM_SIGNS_X, "y": SYM_SIGNS_Y, HALF_TURN: HALF_TURN_SIGNS}[axis]


def _cracks_invariant(scene: Scene, axis: str) -> bool:
    scale = max(scene.plate.width, scene.plate.length)
    segs = [(tuple(c.start), tuple(c.end)) for c in scene.cracks]
    fx, fy = _flips(axis)
    for p0, p1 in segs:
        m = ((fx * p0[0], fy * p0[1]), (fx * p1[0], fy * p1[1]))
        if not any(_same_segment(m, q, scale) for q in segs):
            return False
    return True


def _edge_loads(scene: Scene, edge: str) -> list:
    return sorted((ld.kind, ld.value, ld.span or ()) for ld in scene.loads if ld.edge == edge)


def _holes_invariant(scene: Scene, axis: str) -> bool:
    tol = _TOL * max(scene.plate.width, scene.plate.length)
    regs = [h.region for h in scene.holes]

    def image(r):
        return r.mirrored("x", 0.0).mirrored("y", 0.0) if axis == HALF_TURN else r.mirrored(axis, 0.0)
    return all(any(image(r).same_as(q, tol) for q in regs) for r in regs)


def _points_invariant(pts, axis: str, scale: float) -> bool:
    fx, fy = _flips(axis)
    return all(any(abs(fx * p[0] - q[0]) <= _TOL * scale and abs(fy * p[1] - q[1]) <= _TOL * scale for q in pts)
               for p in pts)


def _spans_invariant(scene: Scene, axis: str) -> bool:
    """Supported parts of the edges along the mirror's axis map onto themselves (x = 0: bottom and top)."""
    scale = max(scene.plate.width, scene.plate.length)
    for e in (("bottom", "top") if axis == "x" else ("left", "right")):
        sp_ = scene.support_span(e)
        if sp_ is not None and abs(sp_[0] + sp_[1]) > _TOL * scale:
            return False
    return True


def loads_symmetric(scene: Scene, grid: Grid, axis: str) -> bool:
    """Is every block's load vector on the whole plate its own mirror image (with the mirror's signs; ``axis``
    may be ``HALF_TURN``: its own half-turn image)?"""
    from .loads import load_vector

    mirror = _mirror_points(grid, axis)
    if mirror is None:
        return False
    signs = _signs(axis)
    for block in {LOAD_BLOCK[ld.kind] for ld in scene.loads}:
        comps = list(BLOCK_COMPONENTS[block])
        f = load_vector(scene, grid, block).reshape(grid.n_real, len(comps))
        g = f[mirror] * signs[comps]
        if not np.allclose(g, f, rtol=1e-10, atol=1e-12 * max(float(np.abs(f).max()), 1e-300)):
            return False
    return True


def _mirror_points(grid: Grid, axis: str):
    """Plate point of each plate point's mirror image about x = 0 or y = 0, or of its half-turn image
    (``HALF_TURN``); None when one has none."""
    n = grid.n_real
    i, j = grid.ij[:n, 0], grid.ij[:n, 1]
    fx, fy = _flips(axis)
    mi = grid.nx - 1 - i if fx < 0 else i
    mj = grid.ny - 1 - j if fy < 0 else j
    m = grid.point_of_cell(mi, mj)
    return None if (m < 0).any() else m


def mask_symmetric(grid: Grid, axis: str) -> bool:
    """Is the whole plate's bond mask its own mirror image about x = 0 (``axis="x"``) or y = 0?

    Needed on top of the geometric test: a crack through a line of points cuts bonds by a side
    rule (grid.bond_cut) that a mirror does not preserve."""
    n = grid.n_real
    di = np.rint(grid.off_c * grid.off_xi / grid.dx).astype(np.int64)
    dj = np.rint(grid.off_s * grid.off_xi / grid.dx).astype(np.int64)
    index = {(a, b): k for k, (a, b) in enumerate(zip(di, dj))}
    fx, fy = _flips(axis)
    mirror_off = np.array([index[(int(fx) * a, int(fy) * b)] for a, b in zip(di, dj)])
    mirror_pt = _mirror_points(grid, axis)
    if mirror_pt is None:
        return False
    return bool(_mask_mirrored(n, len(di), grid.fam_ptr, grid.fam_off, mirror_pt.astype(np.int64),
                               mirror_off.astype(np.int64)))


@nb.njit(cache=True)
def _mask_mirrored(n, n_off, fam_ptr, fam_off, mirror_pt, mirror_off):
    """Has every plate point ``p < n`` the bonds of its image ``mirror_pt[p]`` mapped by ``mirror_off`` (a family
    holds each offset once: the same count and every mapped offset present)?  One pass over the bonds (the NumPy
    form built and fancy-indexed the (n, n_off) mask twice: 0.11 s a plane at 320 x 320, twice a growth step)."""
    present = np.zeros((n, n_off), dtype=np.bool_)
    for p in range(n):
        for t in range(fam_ptr[p], fam_ptr[p + 1]):
            present[p, fam_off[t]] = True
    for p in range(n):
        m = mirror_pt[p]
        if fam_ptr[p + 1] - fam_ptr[p] != fam_ptr[m + 1] - fam_ptr[m]:
            return False
        for t in range(fam_ptr[p], fam_ptr[p + 1]):
            if not present[m, mirror_off[fam_off[t]]]:
                return False
    return True


def mask_point_symmetric(grid: Grid) -> bool:
    """Is the whole plate's bond mask its own half-turn image?  (As :func:`mask_symmetric`; the side rule of
    ``grid.bond_cut`` for a point on a crack line is half-turn invariant for an inclined crack about its own
    midpoint, not for a crack along an axis, nor for two cracks that are each other's image.)"""
    return mask_symmetric(grid, HALF_TURN)


def _reversed(span):
    return None if span is None else (-span[1], -span[0])


def _half_turn_loads(scene: Scene, e1: str, e2: str) -> bool:
    """Are the loads of edge ``e2`` the half-turn images of those of ``e1``: the same kind and value, the span
    reversed (``from``/``to`` -> ``-to``/``-from``); an edge shear changes sign (it acts along +x on both the
    top and the bottom edge, and the half-turn reverses it)."""
    def loads(e, flip):
        return sorted((ld.kind, -ld.value if flip and ld.kind == "edge_shear" else ld.value,
                       (_reversed(ld.span) if flip else ld.span) or ()) for ld in scene.loads if ld.edge == e)
    return loads(e1, True) == loads(e2, False)


def _point_symmetric(scene: Scene, grid: Grid | None) -> bool:
    """Is the scene its own image under the half-turn (x, y) -> (-x, -y) (module docstring), and can the half
    y > 0 be solved (an even number of cells along y, at least a layer deep)?"""
    layer = scene.discretization.layer_depth
    if scene.ny % 2 or scene.ny // 2 < layer:
        return False
    for e1, e2 in (("left", "right"), ("bottom", "top")):
        if scene.support_kind(e1) != scene.support_kind(e2) or \
                _reversed(scene.support_span(e1)) != scene.support_span(e2):
            return False
        if not _half_turn_loads(scene, e1, e2):
            return False
    if not _points_invariant(scene.point_supports, HALF_TURN, max(scene.plate.width, scene.plate.length)):
        return False
    if not (_cracks_invariant(scene, HALF_TURN) and _holes_invariant(scene, HALF_TURN)):
        return False
    if grid is not None and (scene.cracks or scene.holes) and not mask_point_symmetric(grid):
        return False
    if grid is not None and not loads_symmetric(scene, grid, HALF_TURN):
        return False
    return True


def detect(scene: Scene, grid: Grid | None = None) -> tuple[str, ...]:
    """Symmetries of the scene usable for a reduction: the mirror planes, a subset of ("x", "y"); when there is
    none, ``("point",)`` (``grid.HALF_TURN``) if the scene is its own half-turn image; else ``()``.

    ``grid`` (the whole plate's, optional) lets the bond masks be checked as well; without it only
    the geometry, supports and loads are compared."""
    planes = []
    layer = scene.discretization.layer_depth
    for axis, (e1, e2), n in (("x", ("left", "right"), scene.nx), ("y", ("bottom", "top"), scene.ny)):
        if n % 2 or n // 2 < layer:
            continue
        if scene.support_kind(e1) != scene.support_kind(e2) or scene.support_span(e1) != scene.support_span(e2):
            continue
        if not _spans_invariant(scene, axis):
            continue
        if not _points_invariant(scene.point_supports, axis, max(scene.plate.width, scene.plate.length)):
            continue
        if _edge_loads(scene, e1) != _edge_loads(scene, e2):
            continue
        if not (_cracks_invariant(scene, axis) and _holes_invariant(scene, axis)):
            continue
        if grid is not None and (scene.cracks or scene.holes) and not mask_symmetric(grid, axis):
            continue
        if grid is not None and not loads_symmetric(scene, grid, axis):
            continue
        planes.append(axis)
    if not planes and _point_symmetric(scene, grid):
        return (HALF_TURN,)
    return tuple(planes)


def expand(full: Grid, reduced: Grid, u_reduced: np.ndarray) -> np.ndarray:
    """Map the reduced solution (n_reduced, 5) onto every point of the whole plate (n_full, 5)."""
    ij = full.ij[: full.n_real]
    i, j = ij[:, 0].copy(), ij[:, 1].copy()
    sign = np.ones((full.n_real, 5))
    if HALF_TURN in reduced.symmetry:           # the half y < 0: the half-turn image of the kept half
        low = j < reduced.j0
        i[low] = full.nx - 1 - i[low]
        j[low] = 2 * reduced.j0 - 1 - j[low]
        sign[low] *= HALF_TURN_SIGNS
    if "x" in reduced.symmetry:
        left = i < reduced.i0
        i[left] = 2 * reduced.i0 - 1 - i[left]
        sign[left] *= SYM_SIGNS_X
    if "y" in reduced.symmetry:
        low = j < reduced.j0
        j[low] = 2 * reduced.j0 - 1 - j[low]
        sign[low] *= SYM_SIGNS_Y
    k = reduced.point_of_cell(i - reduced.i0, j - reduced.j0)
    return u_reduced[k] * sign


def describe(planes: tuple[str, ...]) -> str:
    return {(): "none", ("x",): "half (mirror plane x = 0)", ("y",): "half (mirror plane y = 0)",
            ("x", "y"): "quarter (mirror planes x = 0 and y = 0)",
            (HALF_TURN,): "half (half-turn about the centre)"}[tuple(planes)]
