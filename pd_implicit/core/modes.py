"""Rigid motion: the zero-energy modes of a block, the near-nullspace the multigrid is given, the DOFs whose
pinning removes the rigid modes of an unsupported plate, and the check that every piece the cracks leave is
held against them (:func:`check_held`, using the scene's rule :func:`pd_implicit.scene.holds`)."""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from ..geometry import segment_distance
from ..scene import EDGES, Scene, SceneError, holds
from .ghosts import HALF_TURN_SIGNS, SYM_SIGNS_X, SYM_SIGNS_Y
from .grid import BLOCK_COMPONENTS, HALF_TURN, Grid, block_size


def point_support_points(scene: Scene, grid: Grid) -> np.ndarray:
    """Plate points of ``grid`` held at w = 0 by the point supports: for each support whose place lies on this
    grid (a reduced grid holds the x >= 0 / y >= 0 part; under the half-turn, y >= 0), the plate point nearest to it, or all of them when
    several are equally near (to 1e-9 dx; a support midway between points holds them all, symmetrically)."""
    pts = grid.points
    if not scene.point_supports or pts.shape[0] == 0:
        return np.zeros(0, dtype=np.int64)
    W, L, dx = scene.plate.width, scene.plate.length, grid.dx
    x0, y0 = -W / 2 + grid.i0 * dx, -L / 2 + grid.j0 * dx
    out = []
    for ax, ay in scene.point_supports:
        if ax < x0 - 1e-9 * dx or ay < y0 - 1e-9 * dx:
            continue                        # on the other side of a mirror plane: its image is a support too
        d = np.hypot(pts[:, 0] - ax, pts[:, 1] - ay)
        out.extend(np.flatnonzero(d <= d.min() + 1e-9 * dx).tolist())
    return np.unique(np.array(out, dtype=np.int64))


def _mode_fields(x: np.ndarray, y: np.ndarray, block: str) -> list:
    """The rigid motions of a block at the points (x, y), each as an (n, components) array."""
    one, zero = np.ones_like(x), np.zeros_like(x)
    if block == "in_plane":
        return [np.column_stack([one, zero]), np.column_stack([zero, one]), np.column_stack([-y, x])]
    return [np.column_stack([one, zero, zero]), np.column_stack([y, one, zero]), np.column_stack([x, zero, -one])]


def _mirror_compatible(block: str, planes) -> list:
    """Which rigid motions are their own mirror images about every plane in ``planes`` (with the signs of the
    mirrored fictitious layer, ``ghosts.SYM_SIGNS_X`` / ``_Y``; ``grid.HALF_TURN`` in ``planes``: their own
    half-turn images, with ``ghosts.HALF_TURN_SIGNS``): only those stay zero-energy modes of a
    symmetry-reduced grid (a translation across a plane, or a rotation, strains the bonds across it)."""
    comps = list(BLOCK_COMPONENTS[block])
    p = np.array([[0.3, 0.7], [1.1, -0.4], [-0.8, 0.5]])       # three generic points
    keep = []
    for k, field in enumerate(_mode_fields(p[:, 0], p[:, 1], block)):
        ok = True
        for axis in planes:
            signs, q = {"x": (SYM_SIGNS_X, p * [-1, 1]), "y": (SYM_SIGNS_Y, p * [1, -1]),
                        HALF_TURN: (HALF_TURN_SIGNS, -p)}[axis]
            ok &= bool(np.allclose(_mode_fields(q[:, 0], q[:, 1], block)[k], field * signs[comps]))
        if ok:
            keep.append(k)
    return keep


def rigid_modes(grid: Grid, block: str) -> np.ndarray:
    """Zero-energy modes of an unsupported block, as columns (n_dofs, m).

    In plane: two translations and the rotation.  Out of plane: ``w = 1``;
    ``w = y, theta_x = 1``; ``w = x, theta_y = -1`` (model-notes section 6).  On a symmetry-reduced grid
    only the motions that are their own mirror images (:func:`_mirror_compatible`): about x = 0 the
    translation along y and, out of plane, w = 1 and w = y; about both planes none in plane and w = 1 out
    of plane (``m`` may then be 0); under the half-turn the rotation in plane and w = 1 out of plane.
    """
    fields = _mode_fields(grid.points[:, 0], grid.points[:, 1], block)
    keep = _mirror_compatible(block, grid.symmetry) if grid.symmetry else range(len(fields))
    if not keep:
        return np.zeros((grid.points.shape[0] * block_size(block), 0))
    return np.column_stack([fields[k].ravel() for k in keep])


def near_nullspace(grid: Grid, block: str) -> np.ndarray:
    """Near-nullspace candidates for smoothed aggregation (columns).

    In plane: the rigid modes.  Out of plane: the rigid modes plus the three quadratic Kirchhoff
    modes (shear-free fields ``theta = (w_,y, -w_,x)`` with w = x^2/2, xy, y^2/2), which are the
    low-energy modes of thin plates (measured: 12 instead of 21 CG iterations at h/dx = 2, 27-40
    instead of 70-92 at h/dx = 0.4).
    """
    R = np.column_stack([m.ravel() for m in _mode_fields(grid.points[:, 0], grid.points[:, 1], block)])
    if block != "out_of_plane":
        return R     # all three rigid motions, also on a reduced grid (they stay low-energy there)
    x, y = grid.points[:, 0], grid.points[:, 1]
    z = np.zeros_like(x)
    q = [np.column_stack([x * x / 2, z, -x]), np.column_stack([x * y, x, -y]), np.column_stack([y * y / 2, y, z])]
    return np.column_stack([R] + [m.ravel() for m in q])


def pin_dofs(grid: Grid, block: str, modes: np.ndarray | None = None) -> np.ndarray:
    """DOFs whose pinning removes the rigid modes ``modes`` (default :func:`rigid_modes`) of an unsupported
    block (then projected out): from the candidates u, v at the lower-left corner and v at the lower-right
    one in plane, w at the lower-left, lower-right and upper-left corners out of plane, the first ones that
    make ``modes[pins]`` invertible (all three on a whole plate)."""
    R = rigid_modes(grid, block) if modes is None else modes
    nc = block_size(block)
    pts = grid.points
    a = int(np.argmin(pts[:, 0] + pts[:, 1]))          # lower-left corner
    b = int(np.argmax(pts[:, 0] - pts[:, 1]))          # lower-right corner
    c = int(np.argmax(-pts[:, 0] + pts[:, 1]))         # upper-left corner
    cand = [a * nc + 0, a * nc + 1, b * nc + 1] if block == "in_plane" else [a * nc, b * nc, c * nc]
    pins: list = []
    for d in cand:
        if len(pins) < R.shape[1] and np.linalg.matrix_rank(R[pins + [d]], tol=1e-9) == len(pins) + 1:
            pins.append(d)
    if len(pins) < R.shape[1]:                         # pragma: no cover - the candidates always suffice
        raise AssertionError(f"no pins found for {R.shape[1]} rigid modes")
    return np.array(pins, dtype=np.int64)


#: bit of each edge in :func:`_ghost_edges`
_EDGE_BIT = {"left": 1, "right": 2, "bottom": 4, "top": 8}


def _ghost_edges(grid: Grid) -> np.ndarray:
    """Bitmask of the edges (left 1, right 2, bottom 4, top 8) each point lies beyond."""
    i, j = grid.ij[:, 0], grid.ij[:, 1]
    return ((i < 0) * 1 + (i >= grid.nx) * 2 + (j < 0) * 4 + (j >= grid.ny) * 8).astype(np.int64)


def pieces(grid: Grid) -> tuple[int, np.ndarray]:
    """Connected pieces of the plate through its intact bonds: ``(count, label per plate point)``."""
    n = grid.n_real
    if n == 0:
        return 0, np.zeros(0, dtype=np.int32)
    # the families are already CSR over the points: the plate points' rows, a bond into a ghost turned into a
    # self-loop (no connection); built directly, not through COO (7.5 s -> ~1 s at 1000 x 1000 points)
    indptr = grid.fam_ptr[: n + 1]
    q = grid.fam_j[: indptr[-1]]
    rows = np.repeat(np.arange(n, dtype=q.dtype), np.diff(indptr))
    cols = np.where(q < n, q, rows)
    A = sp.csr_matrix((np.ones(cols.shape[0], dtype=np.int8), cols, indptr), shape=(n, n))
    # weak components of the directed graph are the undirected ones (and scipy finds them faster)
    return connected_components(A, directed=True, connection="weak")


def check_held(scene: Scene, grid: Grid, blocks) -> None:
    """Every piece the cracks and holes leave must be held against the rigid modes of each loaded block (an
    unsupported plate in one piece is allowed: its load is checked for self-equilibrium, and its rigid modes
    are removed after the solve). Each piece's supports are the parts of the supported edges it touches
    (through bonds from its points into the fictitious layers) and the point supports on it, combined by
    :func:`pd_implicit.scene.holds`. Raises :class:`SceneError` naming ``crack`` or ``hole[k]`` (a piece cut
    loose), ``hole[k]`` (a hole that takes away what held the plate) or ``support``."""
    if grid.n_real == 0:
        raise SceneError(_covering_hole(scene), "the holes cover the whole plate: nothing is left to solve")
    ncomp, label = pieces(grid)
    if scene.unsupported:
        raise_if_cut(scene, grid.points, label, ncomp)
        return
    n = grid.n_real
    p = np.repeat(np.arange(grid.n_all), np.diff(grid.fam_ptr))
    q = grid.fam_j.astype(np.int64)
    ghost = (p < n) & (q >= n)
    gedge = _ghost_edges(grid)[q[ghost]]
    pl, px = label[p[ghost]], grid.x[p[ghost]]
    raise_if_unheld(scene, grid, blocks, label, ncomp, pl, gedge, px)


def raise_if_cut(scene: Scene, points: np.ndarray, label: np.ndarray, ncomp: int) -> None:
    """An unsupported plate must stay in one piece (``label`` of the plate ``points``, ``ncomp`` pieces)."""
    if ncomp == 1:
        return
    sizes = np.bincount(label)
    small = int(np.argmin(sizes))
    pts = points[label == small]
    c = pts.mean(axis=0)
    raise SceneError(_cutter(scene, pts), f"the cracks and holes cut the unsupported plate into {ncomp} pieces "
                                          f"(one of {sizes[small]} points around ({c[0]:.4g}, {c[1]:.4g}))")


def raise_if_unheld(scene: Scene, grid: Grid, blocks, label, ncomp: int, pl, gedge, px) -> None:
    """Every piece (``label`` of ``grid``'s plate points) held against each block's rigid modes: ``pl``, ``gedge``,
    ``px`` are the piece, the edge bits of the layer it reaches and the position of every bond into a support's
    layer (:func:`check_held`; :func:`pd_implicit.core.symmetry.check_held_reduced` gives them for the whole
    plate from a reduced grid)."""
    hw, hl = scene.plate.width / 2, scene.plate.length / 2
    held_pts = point_support_points(scene, grid)
    for c in range(ncomp):
        kinds = {}
        for e in EDGES:
            kind = scene.support_kind(e)
            sel = (pl == c) & ((gedge & _EDGE_BIT[e]) > 0)
            if kind == "free" or not sel.any():
                continue
            along, half = (0, hw) if e in ("bottom", "top") else (1, hl)
            coord = px[sel, along] / half
            kinds[e] = (kind, (float(coord.min()), float(coord.max())))
        on = held_pts[label[held_pts] == c]
        points = [(grid.x[k, 0] / hw, grid.x[k, 1] / hl) for k in on]
        if all(holds(block, kinds, points) for block in blocks):
            continue
        pts = grid.points[label == c]
        cx, cy = pts.mean(axis=0)
        what = "the plate" if ncomp == 1 else f"a piece of {len(pts)} points around ({cx:.4g}, {cy:.4g})"
        ss = [e for e, k in kinds.items() if k[0] == "simply_supported"]
        touches = ", ".join(ss + [f"{len(points)} point support(s)"] * bool(points)) or "no support"
        field = _cutter(scene, pts) if ncomp > 1 else _hole_on_supports(scene, kinds) or "support"
        raise SceneError(field, f"{what} is not held by any support against rigid motion (touches: {touches})")


def _covering_hole(scene: Scene) -> str:
    for k, h in enumerate(scene.holes):
        if h.region.contains(0.0, 0.0, closed=True):
            return f"hole[{k}]"
    return "hole[0]" if scene.holes else "hole"


def _cutter(scene: Scene, pts: np.ndarray) -> str:
    """What cut a piece loose: the hole nearest to it when it lies along a hole's rim and no crack comes
    nearer, else ``crack``."""
    if not scene.holes:
        return "crack"
    d = [float(h.region.distance_to_outline(pts[:, 0], pts[:, 1]).min()) for h in scene.holes]
    k = int(np.argmin(d))
    if scene.cracks:
        dc = min(float(segment_distance(pts[:, 0], pts[:, 1], c.start, c.end).min()) for c in scene.cracks)
        if dc < d[k]:
            return "crack"
    return f"hole[{k}]"


def _hole_on_supports(scene: Scene, touched: dict) -> str | None:
    """A hole over a supported edge that the plate no longer touches (the hole took its support away)."""
    hw, hl = scene.plate.width / 2, scene.plate.length / 2
    at = {"left": ("x", -hw), "right": ("x", hw), "bottom": ("y", -hl), "top": ("y", hl)}
    for e in EDGES:
        if scene.support_kind(e) == "free" or e in touched:
            continue
        axis, v = at[e]
        for k, h in enumerate(scene.holes):
            xmin, xmax, ymin, ymax = h.region.bounds()
            if (axis == "x" and xmin <= v <= xmax) or (axis == "y" and ymin <= v <= ymax):
                return f"hole[{k}]"
    return None
