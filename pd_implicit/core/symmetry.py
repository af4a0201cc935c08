"""Mirror and half-turn symmetry: detect it, solve the half or quarter plate, expand the solution to the whole plate.

A scene is symmetric about x = 0 when the supports of the left and right edges are the same (kind and
supported part), the supported parts of the top and bottom edges and the point supports map onto
themselves, the sets of crack segments and of holes map onto themselves, and (checked on the whole plate's
grid) the bond mask and every block's load vector are their own mirror images.  Likewise about y = 0.  The reduced grid keeps
the half x > 0 (and/or y > 0) and puts a fictitious layer beyond the plane that mirrors the solution
(``ghosts.SYM_SIGNS_X``/``_Y``) through the same boundary map ``u_all = P u_free`` as every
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
point (-x, y') with ``ghosts.HALF_TURN_SIGNS`` (= ``SYM_SIGNS_X * SYM_SIGNS_Y``: u, v, theta_x, theta_y odd, w
even).  It is used only when no mirror plane applies: a scene with one mirror and the half-turn has the other
mirror too (and the quarter model is smaller), so the two are never combined.  An unsupported plate keeps the
rigid motions that are their own half-turn images (the rotation in plane, w = 1 out of plane).
"""
from __future__ import annotations

import numba as nb
import numpy as np

from ..scene import LOAD_BLOCK, Scene
from .ghosts import HALF_TURN_SIGNS, SYM_SIGNS_X, SYM_SIGNS_Y
from .grid import BLOCK_COMPONENTS, HALF_TURN, Grid, Layout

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

    checks = grid if isinstance(grid, _Checks) else None
    if checks is not None:
        grid = checks.points
    mirror = checks.mirror(axis) if checks is not None else _mirror_points(grid, axis)
    if mirror is None:
        return False
    signs = _signs(axis)
    for block in {LOAD_BLOCK[ld.kind] for ld in scene.loads}:
        comps = list(BLOCK_COMPONENTS[block])
        f = (checks.load_vector(scene, block) if checks is not None else
             load_vector(scene, grid, block)).reshape(grid.n_real, len(comps))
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
    rule (grid.bond_cut) that a mirror does not preserve.  ``grid`` may be the whole plate's layout checks
    (:class:`_Checks`): then :func:`mask_symmetric_layout`."""
    if isinstance(grid, _Checks):
        return mask_symmetric_layout(grid.layout, axis, grid.points, grid.families(), grid.mirror(axis))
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


def _point_symmetric(scene: Scene, grid: Grid | None, loads_known: bool = False) -> bool:
    """Is the scene its own image under the half-turn (x, y) -> (-x, -y) (module docstring), and can the half
    y > 0 be solved (an even number of cells along y, at least a layer deep)?  ``loads_known``: the load vectors'
    half-turn symmetry is known (:func:`detect`)."""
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
    if grid is not None and not loads_known and not loads_symmetric(scene, grid, HALF_TURN):
        return False
    return True


def detect(scene: Scene, grid: Grid | None = None, *, layout: Layout | None = None,
           loads_known: tuple[str, ...] = ()) -> tuple[str, ...]:
    """Symmetries of the scene usable for a reduction: the mirror planes, a subset of ("x", "y"); when there is
    none, ``("point",)`` (``grid.HALF_TURN``) if the scene is its own half-turn image; else ``()``.

    ``grid`` (the whole plate's, optional) lets the bond masks be checked as well; without it only
    the geometry, supports and loads are compared.  ``layout`` (the whole plate's
    :func:`pd_implicit.core.grid.grid_layout`, instead of ``grid``): the same checks without the whole grid
    (:func:`mask_symmetric_layout`, the load vectors on its points).  ``loads_known``: the planes (or the half-turn)
    whose load vectors are known to be symmetric (a crack growth step: the loads are the previous step's, which
    was reduced by them), not checked again."""
    if layout is not None:
        grid = _Checks(layout)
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
        if grid is not None and axis not in loads_known and not loads_symmetric(scene, grid, axis):
            continue
        planes.append(axis)
    if not planes and _point_symmetric(scene, grid, HALF_TURN in loads_known):
        return (HALF_TURN,)
    return tuple(planes)


def solved_points(scene: Scene, symmetry: bool | None = None) -> float:
    """The plate points a solve of ``scene`` works on, from the scene alone: the whole plate's ``nx * ny``, halved
    for each mirror plane or the half-turn that :func:`detect` finds in its geometry when ``symmetry`` (default: the
    scene's ``discretization.symmetry``) is on.  An estimate before any grid: holes and the bond-mask check
    are not counted."""
    use = scene.discretization.symmetry if symmetry is None else symmetry
    return scene.nx * scene.ny * 0.5 ** len(detect(scene) if use else ())


def _fold(full: Grid, reduced: Grid, rows: np.ndarray | None = None):
    """The whole plate's points (or ``rows`` of them) folded into the kept part: ``(k, turned, left, low)``, ``k`` the
    reduced grid's plate point each is the image of, and which folds took it there (the half-turn, the mirror x = 0,
    the mirror y = 0)."""
    ij = full.ij[: full.n_real] if rows is None else full.ij[rows]
    i, j = ij[:, 0].copy(), ij[:, 1].copy()
    none = np.zeros(len(i), dtype=bool)
    turned = left = low = none
    if HALF_TURN in reduced.symmetry:           # the half y < 0: the half-turn image of the kept half
        turned = j < reduced.j0
        i[turned] = full.nx - 1 - i[turned]
        j[turned] = 2 * reduced.j0 - 1 - j[turned]
    if "x" in reduced.symmetry:
        left = i < reduced.i0
        i[left] = 2 * reduced.i0 - 1 - i[left]
    if "y" in reduced.symmetry:
        low = j < reduced.j0
        j[low] = 2 * reduced.j0 - 1 - j[low]
    return reduced.point_of_cell(i - reduced.i0, j - reduced.j0), turned, left, low


def expand(full: Grid, reduced: Grid, u_reduced: np.ndarray) -> np.ndarray:
    """Map the reduced solution (n_reduced, 5) onto every point of the whole plate (n_full, 5)."""
    k, turned, left, low = _fold(full, reduced)
    sign = np.ones((full.n_real, 5))
    sign[turned] *= HALF_TURN_SIGNS
    sign[left] *= SYM_SIGNS_X
    sign[low] *= SYM_SIGNS_Y
    return u_reduced[k] * sign


def describe(planes: tuple[str, ...]) -> str:
    return {(): "none", ("x",): "half (mirror plane x = 0)", ("y",): "half (mirror plane y = 0)",
            ("x", "y"): "quarter (mirror planes x = 0 and y = 0)",
            (HALF_TURN,): "half (half-turn about the centre)"}[tuple(planes)]


# ------------------------------------------------ the checks of a reduction without the whole grid (issue 30)
class _Checks:
    """The whole plate as :func:`detect` checks it without building its grid: its :class:`Layout` (points,
    boundary map, what cuts the bonds) and a grid of its points alone (no families) for the load vectors."""

    def __init__(self, layout: Layout):
        self.layout = layout
        self.points = layout.grid()
        self._loads = {}
        self._families = None
        self._mirrors = {}

    def mirror(self, axis: str):
        """:func:`_mirror_points` of the plate's points (computed once per axis for every check)."""
        if axis not in self._mirrors:
            self._mirrors[axis] = _mirror_points(self.points, axis)
        return self._mirrors[axis]

    def load_vector(self, scene: Scene, block: str) -> np.ndarray:
        """The whole plate's load vector of ``block`` (computed once for every plane checked)."""
        from .loads import load_vector

        if block not in self._loads:
            self._loads[block] = load_vector(scene, self.points, block)
        return self._loads[block]

    def families(self):
        """``(rows, fam_ptr, fam_off)``: the families of the points near a cut (:func:`near_cuts`) and of all their
        images under both mirrors and the half-turn, built once for every plane checked."""
        if self._families is None:
            sel = near_cuts(self.layout)
            for axis in ("x", "y", HALF_TURN):
                m = self.mirror(axis)
                if m is not None:
                    sel[m[sel]] = True
            rows = np.flatnonzero(sel)
            ptr, off = self.layout.families_of(rows) if rows.size else (None, None)
            self._families = (rows, ptr, off)
        return self._families


def near_cuts(layout: Layout) -> np.ndarray:
    """(n_real,) bool: the plate points of ``layout`` within a horizon and a spacing of a segment the bonds are
    tested against or of a hole (or their images in the layers): the only points a bond of which can be cut
    (a bond is at most delta + dx/2 long)."""
    from ..geometry import segment_distance

    n = layout.n_real
    pts = layout.x[:n]
    reach = layout.delta + layout.dx
    near = np.zeros(n, dtype=bool)
    for seg in layout.masking:      # the segment's box first: a few comparisons a point instead of the distance
        box = np.flatnonzero((pts[:, 0] >= min(seg[0], seg[2]) - reach) & (pts[:, 0] <= max(seg[0], seg[2]) + reach)
                             & (pts[:, 1] >= min(seg[1], seg[3]) - reach) & (pts[:, 1] <= max(seg[1], seg[3]) + reach))
        near[box[segment_distance(pts[box, 0], pts[box, 1], seg[0:2], seg[2:4]) <= reach]] = True
    for reg in layout.regions:
        near |= reg.distance_to_outline(pts[:, 0], pts[:, 1]) <= reach
        near |= reg.contains(pts[:, 0], pts[:, 1], closed=True)
    return near


def mask_symmetric_layout(layout: Layout, axis: str, points: Grid | None = None, families=None,
                          mirror_pt: np.ndarray | None = None) -> bool:
    """:func:`mask_symmetric` of the whole plate from its layout: the points (plate and ghosts) that exist are
    their own mirror image (so is then every family no bond of which is cut), and the families of the points
    near a crack or a hole (:func:`near_cuts`) and of their images, built for those points alone, are each
    other's mirror images.  (Stricter than the whole grid's test only where a point exists whose image does
    not, whose bonds would all have to be cut for the whole grid's test to pass.)  ``points``: the layout's grid
    of points; ``families``: ``(rows, fam_ptr, fam_off)`` of a set of points closed under the mirror that holds
    every point near a cut (:meth:`_Checks.families`), when already built; ``mirror_pt``: the points' mirror map
    (:func:`_mirror_points`), when already built."""
    fx, fy = _flips(axis)
    exists = layout.lookup >= 0
    i_lo, j_lo = layout.lo
    if fx < 0:
        if -i_lo != i_lo + exists.shape[1] - layout.nx:
            return False
        exists_m = exists[:, ::-1]
    else:
        exists_m = exists
    if fy < 0:
        if -j_lo != j_lo + exists.shape[0] - layout.ny:
            return False
        exists_m = exists_m[::-1, :]
    if not np.array_equal(exists, exists_m):
        return False
    if mirror_pt is None:
        mirror_pt = _mirror_points(points if points is not None else layout.grid(), axis)
    if mirror_pt is None:
        return False
    if families is None:
        sel = near_cuts(layout)
        sel[mirror_pt[sel]] = True
        rows = np.flatnonzero(sel)
        ptr, off = layout.families_of(rows) if rows.size else (None, None)
    else:
        rows, ptr, off = families
    if rows.size == 0:
        return True
    pos = -np.ones(layout.n_real, dtype=np.int64)
    pos[rows] = np.arange(rows.size)
    index = {(int(a), int(b)): k for k, (a, b) in enumerate(zip(layout.odi, layout.odj))}
    mirror_off = np.array([index[(int(fx) * int(a), int(fy) * int(b))] for a, b in zip(layout.odi, layout.odj)])
    return bool(_mask_mirrored(rows.size, len(layout.odi), ptr, off, pos[mirror_pt[rows]].astype(np.int64),
                               mirror_off.astype(np.int64)))


def elements(planes) -> list:
    """The maps of a reduction's symmetry group as coordinate signs ``(sx, sy)``, the identity first."""
    if HALF_TURN in planes:
        return [(1, 1), (-1, -1)]
    xs = (1, -1) if "x" in planes else (1,)
    ys = (1, -1) if "y" in planes else (1,)
    return [(sx, sy) for sy in ys for sx in xs]


def image_points(whole: Grid, reduced: Grid, element) -> np.ndarray:
    """Whole-plate point of the image under ``element`` (``(sx, sy)``) of each plate point of ``reduced``."""
    ij = reduced.ij[: reduced.n_real]
    i, j = ij[:, 0] + reduced.i0, ij[:, 1] + reduced.j0
    if element[0] < 0:
        i = whole.nx - 1 - i
    if element[1] < 0:
        j = whole.ny - 1 - j
    return whole.point_of_cell(i, j)


def preimages(whole: Grid, reduced: Grid, rows: np.ndarray | None = None):
    """For every whole-plate point (or the points ``rows`` only): the plate point of ``reduced`` it is the image of
    and the index of that element in :func:`elements` (the inverse of :func:`image_points`, as :func:`expand` maps).
    With ``rows`` each point's cell is folded into the kept part directly (as :func:`expand` does), without
    mapping the whole reduced grid: the same values (tests/core/test_symmetry.py)."""
    if rows is not None:
        return _preimages_of(whole, reduced, np.asarray(rows, dtype=np.int64))
    els = elements(reduced.symmetry)
    k = np.empty(whole.n_real, dtype=np.int64)
    e = np.empty(whole.n_real, dtype=np.int64)
    for n, el in enumerate(els):
        img = image_points(whole, reduced, el)
        k[img] = np.arange(reduced.n_real)
        e[img] = n
    return k, e


def _preimages_of(whole: Grid, reduced: Grid, rows: np.ndarray):
    k, turned, left, low = _fold(whole, reduced, rows)
    sx, sy = np.where(turned | left, -1, 1), np.where(turned | low, -1, 1)
    code = {el: n for n, el in enumerate(elements(reduced.symmetry))}
    e = np.array([code[(int(a), int(b))] for a, b in zip(sx, sy)], dtype=np.int64) if rows.size else \
        np.empty(0, dtype=np.int64)
    return k, e


def check_held_reduced(scene: Scene, reduced: Grid, whole: Grid, blocks) -> None:
    """:func:`pd_implicit.core.modes.check_held` of the whole plate from the reduced grid (its families) and the
    whole plate's points (``whole``: no families needed): the pieces of the reduced grid through its plate bonds
    and their images under the symmetry group are joined by the bonds into the reduction's layer (a bond into the
    layer is a bond to the image of the ghost's plate point), and each whole piece gets the supports its images
    touch.  The same pieces, supports, verdicts and messages as on the whole grid."""
    from scipy.sparse.csgraph import connected_components
    import scipy.sparse as sp_

    from ..scene import SceneError
    from .modes import _covering_hole, pieces, raise_if_cut, raise_if_unheld

    if reduced.n_real == 0:
        raise SceneError(_covering_hole(scene), "the holes cover the whole plate: nothing is left to solve")
    els = elements(reduced.symmetry)
    ne = len(els)
    compose = {(a, b): els.index((a[0] * b[0], a[1] * b[1])) for a in els for b in els}
    nc, label = pieces(reduced)
    n = reduced.n_real
    p = np.repeat(np.arange(reduced.n_all), np.diff(reduced.fam_ptr))
    q = reduced.fam_j.astype(np.int64)
    ghost = (p < n) & (q >= n)
    p, q = p[ghost], q[ghost]
    I, J = reduced.ij[q, 0] + reduced.i0, reduced.ij[q, 1] + reduced.j0
    inside = (I >= 0) & (I < whole.nx) & (J >= 0) & (J < whole.ny)
    # a bond into the reduction's layer: (piece of p, e) ~ (piece of rep, element of the ghost's image)
    r = reduced.rep[q[inside]]
    Ig, Jg = I[inside], J[inside]
    if HALF_TURN in reduced.symmetry:          # beyond the cut y = 0: the half-turn image
        fx = fy = np.where(Jg < reduced.j0, -1, 1)
    else:                                       # beyond a mirror plane: its mirror image
        fx = np.where(Ig < reduced.i0, -1, 1) if "x" in reduced.symmetry else np.ones_like(Ig)
        fy = np.where(Jg < reduced.j0, -1, 1) if "y" in reduced.symmetry else np.ones_like(Jg)
    code = np.full(4, -1, dtype=np.int64)             # element index by (sx < 0) + 2 (sy < 0)
    for k, (a, b) in enumerate(els):
        code[int(a < 0) + 2 * int(b < 0)] = k
    ge = code[(fx < 0).astype(np.int64) + 2 * (fy < 0).astype(np.int64)]
    links = np.unique(np.column_stack([label[p[inside]], label[r], ge]).astype(np.int64), axis=0)
    rows, cols = [], []
    for h in range(ne):
        comp = np.array([compose[(els[h], els[g])] for g in range(ne)], dtype=np.int64)
        rows.append(links[:, 0] * ne + h)
        cols.append(links[:, 1] * ne + comp[links[:, 2]])
    rows, cols = np.concatenate(rows), np.concatenate(cols)
    A = sp_.csr_matrix((np.ones(rows.size, dtype=np.int8), (rows, cols)), shape=(nc * ne, nc * ne))
    _, cls = connected_components(A, directed=True, connection="weak")
    # whole-plate points of each (piece, element) node, and the pieces in the whole grid's label order
    img = [image_points(whole, reduced, el) for el in els]
    node_of_whole = np.empty(whole.n_real, dtype=np.int64)
    for h in range(ne):
        node_of_whole[img[h]] = label * ne + h
    whole_label = cls[node_of_whole]
    order = np.unique(whole_label, return_index=True)
    rank = np.empty(order[0].size, dtype=np.int64)
    rank[np.argsort(order[1])] = np.arange(order[0].size)
    whole_label = rank[whole_label]
    ncomp = order[0].size
    if scene.unsupported:
        raise_if_cut(scene, whole.points, whole_label, ncomp)
        return
    # bonds into the supports' layers, from every image of p
    out = ~inside
    bits = ((I[out] < 0) * 1 + (I[out] >= whole.nx) * 2 + (J[out] < 0) * 4 + (J[out] >= whole.ny) * 8).astype(np.int64)
    tl, tb, tx = [], [], []
    for h, (sx, sy) in enumerate(els):
        b = bits.copy()
        if sx < 0:
            b = (b & ~3) | ((b & 1) << 1) | ((b & 2) >> 1)
        if sy < 0:
            b = (b & ~12) | ((b & 4) << 1) | ((b & 8) >> 1)
        k = img[h][p[out]]
        tl.append(whole_label[k])
        tb.append(b)
        tx.append(whole.x[k])
    pl, gedge, px = np.concatenate(tl), np.concatenate(tb), np.concatenate(tx)
    raise_if_unheld(scene, whole, blocks, whole_label, ncomp, pl, gedge, px)
