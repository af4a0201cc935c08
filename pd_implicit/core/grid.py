"""The grid (discretization): cell-centred points, fictitious layers, families, volume correction, crack masking.

Points
    The plate's own points come first (``0 .. n_real-1``, row-major over the cells that hold material:
    ``index = cell[j * nx + i]``, ``-1`` for a cell inside a hole), then the fictitious (ghost) points of
    the layers that edge conditions need.  Free edges get no layer; a support on part of an edge
    (``from``/``to``) gets its layer only along that part (the ghosts whose coordinate along the edge lies
    in it).  Points strictly inside a hole are removed, and so are the ghosts whose mirror image is.

Boundary map
    Every point ``p`` carries ``rep[p]`` (the plate point whose DOFs it copies, ``-1`` for a fixed
    point) and ``sign[p, c]`` for the five components ``u, v, w, theta_x, theta_y``.  This is the
    linear map ``u_all = P u_free`` of model-notes section 4, stored point by point: a plate point maps
    to itself with sign +1, a mirrored ghost to its mirror image with the mirror's signs (every support
    kind is a mirror today: simply supported, clamped and symmetry planes; the cut y = 0 of a half-turn
    reduction maps a ghost at (x, -y') to the plate point (-x, y')); a fixed ghost (rep = -1,
    supported by the kernels for future use) maps to nothing.  A ghost of a clamped layer has a second
    entry, ``rep2[p]`` (``-1`` where unused) with weights ``sign2[p, c]`` (0 where unused): its w, theta_x,
    theta_y are the quadratic through the edge value 0 and the two plate points on its mirror line at the mirror
    distance and one spacing farther (:func:`pd_implicit.core.ghosts.clamped_weights`), ``u_p = sign * u[rep] + sign2 * u[rep2]``
    (a corner ghost beyond two clamped edges keeps the odd copy).  The
    assembler applies ``P^T K P`` on the fly.

Families
    Flat CSR arrays over *all* points: ``fam_ptr``, ``fam_j`` (neighbour), ``fam_off`` (index into the
    offset table, which holds ``xi``, ``cos``, ``sin`` and the volume factor upsilon of Eq. 27).
    Bonds cut by a crack, or whose segment passes through a hole (or the mirror image of one in a
    fictitious layer), are left out; ``n_broken[p]`` counts them (not the bonds to removed points).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from ..geometry import clip_params, encode_regions
from ..scene import EDGES, Scene
from .ghosts import _boundary_map

#: component order of the 5 DOFs at a point
COMPONENTS = ("u", "v", "w", "theta_x", "theta_y")
#: components of each DOF block
BLOCK_COMPONENTS = {"in_plane": (0, 1), "out_of_plane": (2, 3, 4)}


def opposite_offsets(grid: "Grid") -> np.ndarray:
    """(n_off,) int64: for each family offset, the index of its opposite (the bond of the same length in the
    reverse direction); the second-order shear strain's second difference along a bond uses it."""
    di = np.rint(grid.off_c * grid.off_xi / grid.dx).astype(np.int64)
    dj = np.rint(grid.off_s * grid.off_xi / grid.dx).astype(np.int64)
    where = {(a, b): o for o, (a, b) in enumerate(zip(di.tolist(), dj.tolist()))}
    return np.array([where[(-a, -b)] for a, b in zip(di.tolist(), dj.tolist())], dtype=np.int64)


def block_size(block: str) -> int:
    """DOFs per point of a block: 2 in plane (u, v), 3 out of plane (w, theta_x, theta_y)."""
    return len(BLOCK_COMPONENTS[block])

#: edge kinds of a reduced grid's cut (mirror plane, or the line y = 0 of a half-turn reduction): whole layers
REDUCTION_KINDS = ("symmetry", "half_turn")
#: the marker of a half-turn reduction in ``Grid.symmetry`` (beside the mirror planes "x" and "y")
HALF_TURN = "point"


def volume_factor(xi: np.ndarray | float, delta: float, dx: float):
    """Linear volume correction upsilon (Eq. 27, with the partial shell delta - r < xi < delta + r)."""
    r = 0.5 * dx
    xi = np.asarray(xi, dtype=float)
    out = np.where(xi <= delta - r, 1.0, (delta + r - xi) / (2.0 * r))
    return np.clip(out, 0.0, 1.0)


def horizon_offsets(m: float):
    """Integer offsets (di, dj) of a family and their xi/dx, for horizon m = delta/dx.

    A neighbour belongs to the family when it has a positive volume factor, xi < delta + dx/2.
    """
    R = int(math.ceil(m + 0.5))
    di, dj = np.meshgrid(np.arange(-R, R + 1), np.arange(-R, R + 1), indexing="ij")
    di, dj = di.ravel(), dj.ravel()
    rho = np.hypot(di, dj)
    keep = (rho > 0) & (rho < m + 0.5 - 1e-12)
    return di[keep].astype(np.int64), dj[keep].astype(np.int64), rho[keep]


@dataclass
class Grid:
    """Points, boundary map and families of one scene (see module docstring)."""

    dx: float
    h: float
    delta: float
    nx: int                # cells of this grid (the whole plate, or the kept half/quarter)
    ny: int
    n_real: int
    x: np.ndarray          # (n_all, 2)
    ij: np.ndarray         # (n_all, 2) integer cell indices (may be negative for ghosts)
    rep: np.ndarray        # (n_all,) int64
    sign: np.ndarray       # (n_all, 5)
    rep2: np.ndarray       # (n_all,) int64: second entry of a clamped ghost, -1 where unused
    sign2: np.ndarray      # (n_all, 5): its weights, 0 where unused
    fam_ptr: np.ndarray    # (n_all + 1,) int64
    fam_j: np.ndarray      # (n_bonds,) int32
    fam_off: np.ndarray    # (n_bonds,) int16
    off_xi: np.ndarray     # (n_off,) bond length
    off_c: np.ndarray      # (n_off,) cos phi
    off_s: np.ndarray      # (n_off,) sin phi
    off_vol: np.ndarray    # (n_off,) V_j = h dx^2 upsilon
    n_broken: np.ndarray   # (n_all,) bonds removed by cracks
    cracks: np.ndarray     # (n_cracks, 4)  x0, y0, x1, y1
    img_ptr: np.ndarray    # (n_real + 1,) images of each plate point (itself first)
    img: np.ndarray        # all points p with rep[p] == r, then those with rep2[p] == r
    i0: int = 0            # offset of this grid's cells in the whole plate (symmetry reduction)
    j0: int = 0
    symmetry: tuple = ()   # reduction of this grid: mirror planes ("x": x = 0, "y": y = 0) or ("point",): half-turn
    edge_kinds: dict | None = None  # condition of each edge of this grid (incl. "symmetry")
    mask_cracks: np.ndarray | None = None  # segments the bonds were tested against (clipped + mirrored)
    cell: np.ndarray | None = None  # (nx * ny,) plate point of each cell (row-major), -1 inside a hole
    holes: tuple = ()      # the scene's hole regions (geometry.Region)

    @property
    def n_all(self) -> int:
        return self.x.shape[0]

    @property
    def n_bonds(self) -> int:
        return int(self.fam_j.shape[0])

    @property
    def points(self) -> np.ndarray:
        return self.x[: self.n_real]

    @property
    def area(self) -> float:
        return self.dx * self.dx

    def family_size(self) -> np.ndarray:
        return np.diff(self.fam_ptr)

    def point_of_cell(self, i, j) -> np.ndarray:
        """Plate point of cells (i, j) of this grid (-1: inside a hole or outside the grid)."""
        scalar = np.ndim(i) == 0 and np.ndim(j) == 0
        i, j = np.broadcast_arrays(np.atleast_1d(np.asarray(i, dtype=np.int64)), np.atleast_1d(np.asarray(j, dtype=np.int64)))
        ok = (i >= 0) & (i < self.nx) & (j >= 0) & (j < self.ny)
        out = -np.ones(i.shape, dtype=np.int64)
        cell = self.cell if self.cell is not None else np.arange(self.nx * self.ny)
        out[ok] = cell[(j * self.nx + i)[ok]]
        return int(out[0]) if scalar else out


def build_grid(scene: Scene, *, symmetry: tuple[str, ...] = ()) -> Grid:
    """Discretize a scene.

    ``symmetry`` may hold ``"x"`` (mirror plane x = 0) and/or ``"y"`` (plane y = 0): the grid then
    covers only the half x > 0 (and/or y > 0) of the plate, and the plane is an edge of kind
    ``"symmetry"`` whose fictitious layer mirrors the solution (:data:`pd_implicit.core.ghosts.SYM_SIGNS_X`, :data:`pd_implicit.core.ghosts.SYM_SIGNS_Y`).
    The numbers of cells must then be even so that the plane lies between two columns (rows).

    ``symmetry = ("point",)`` (:data:`HALF_TURN`, not combined with the planes): the half-turn about the
    plate's centre.  The grid covers the half y > 0 (an even number of cells along y), and the line y = 0
    is an edge of kind ``"half_turn"`` whose fictitious layer holds at (x, -y') the image of the plate
    point (-x, y') with :data:`pd_implicit.core.ghosts.HALF_TURN_SIGNS`; the cracks and holes seen there are the half-turn images
    of those of the kept half (the scene's own, for a point-symmetric scene).
    """
    lay = grid_layout(scene, symmetry=symmetry)
    ii, jj, x, lookup, lo = lay.ii, lay.jj, lay.x, lay.lookup, lay.lo
    fam_ptr, fam_j, fam_off, n_broken = _families(ii, jj, x, lookup, lo[0], lo[1], *lay.family_args())
    img_ptr, img = _images(lay.rep, lay.n_real, lay.rep2)
    return lay.grid(fam_ptr, fam_j, fam_off, n_broken, img_ptr, img)


@dataclass
class Layout:
    """What :func:`build_grid` knows before the families: the points (plate first, then the ghosts), their
    boundary map, the index lookup on the extended grid, the offsets and what cuts the bonds.  The whole
    plate's layout is cheap (no bond is tested), and a symmetry-reduced run uses it instead of the whole
    grid for its checks (:mod:`pd_implicit.core.symmetry`)."""

    scene: Scene
    symmetry: tuple
    dx: float
    h: float
    delta: float
    nx: int
    ny: int
    i0: int
    j0: int
    kinds: dict
    ii: np.ndarray
    jj: np.ndarray
    x: np.ndarray
    rep: np.ndarray
    sign: np.ndarray
    rep2: np.ndarray
    sign2: np.ndarray
    lookup: np.ndarray
    lo: tuple
    n_real: int
    cell: np.ndarray
    holes: tuple
    odi: np.ndarray
    odj: np.ndarray
    orho: np.ndarray
    cracks: np.ndarray
    masking: np.ndarray          # the segments the bonds are tested against (clipped + mirrored)
    regions: list                # the holes and their images in the layers

    def family_args(self):
        """The arguments of :func:`_families` after the points and the lookup."""
        W, L = self.scene.plate.width, self.scene.plate.length
        codes, par, vptr, verts = encode_regions(self.regions)
        return (self.odi, self.odj, self.masking, crack_tolerance(W, L), codes if codes.shape[0] else None,
                par, vptr, verts)

    def grid(self, fam_ptr=None, fam_j=None, fam_off=None, n_broken=None, img_ptr=None, img=None) -> Grid:
        """The :class:`Grid` of these points with these families (none: a grid of points only, for the
        load vectors, the cells and the point supports of the whole plate)."""
        n_all = self.x.shape[0]
        if fam_ptr is None:
            fam_ptr, fam_j = np.zeros(n_all + 1, dtype=np.int64), np.zeros(0, dtype=np.int32)
            fam_off, n_broken = np.zeros(0, dtype=np.int16), np.zeros(n_all, dtype=np.int64)
            img_ptr, img = _images(self.rep, self.n_real, self.rep2)
        dx, delta = self.dx, self.delta
        off_xi = self.orho * dx
        return Grid(dx=dx, h=self.h, delta=delta, nx=self.nx, ny=self.ny, n_real=self.n_real, x=self.x, i0=self.i0,
                    j0=self.j0, symmetry=tuple(a for a in ("x", "y", HALF_TURN) if a in self.symmetry),
                    edge_kinds=self.kinds, mask_cracks=self.masking,
                    ij=np.column_stack([self.ii, self.jj]).astype(np.int64), rep=self.rep, sign=self.sign,
                    rep2=self.rep2, sign2=self.sign2, fam_ptr=fam_ptr, fam_j=fam_j, fam_off=fam_off, off_xi=off_xi, off_c=self.odi / self.orho,
                    off_s=self.odj / self.orho, off_vol=self.h * dx * dx * volume_factor(off_xi, delta, dx),
                    n_broken=n_broken, cracks=self.cracks, img_ptr=img_ptr, img=img, cell=self.cell, holes=self.holes)

    def families_of(self, rows: np.ndarray):
        """The families (``fam_ptr``, ``fam_off``) of the points ``rows`` alone, as :func:`build_grid` gives them."""
        rows = np.asarray(rows, dtype=np.int64)
        ns = rows.size
        x = np.ascontiguousarray(np.concatenate([self.x[rows], self.x]))
        lookup = np.where(self.lookup >= 0, self.lookup + ns, -1)
        ptr, _, off, _ = _families(self.ii[rows], self.jj[rows], x, lookup, self.lo[0], self.lo[1],
                                   *self.family_args())
        return ptr, off


def grid_layout(scene: Scene, *, symmetry: tuple[str, ...] = ()) -> Layout:
    """The :class:`Layout` of :func:`build_grid` (the same arguments)."""
    dx = scene.discretization.spacing
    m = scene.discretization.horizon
    delta = m * dx
    h = scene.plate.thickness
    W, L = scene.plate.width, scene.plate.length
    nx, ny, i0, j0, kinds = _extent(scene, symmetry)
    depth = scene.discretization.layer_depth
    layers = {e: (depth if kinds[e] in ("simply_supported", "clamped") + REDUCTION_KINDS else 0) for e in kinds}

    ii, jj, n_real, lookup, lo = _points(nx, ny, layers)
    x = np.column_stack([-W / 2 + (i0 + ii + 0.5) * dx, -L / 2 + (j0 + jj + 0.5) * dx])
    rep, sign, rep2, sign2 = _boundary_map(ii, jj, nx, ny, n_real, kinds)
    holes = tuple(hh.region for hh in scene.holes)
    keep = _kept_points(scene, x, ii, jj, nx, ny, n_real, rep, holes, kinds)
    ii, jj, x, rep, sign, rep2, sign2, lookup, n_real, cell = _remove(keep, ii, jj, x, rep, sign, rep2, sign2, lookup,
                                                                       lo, n_real)
    odi, odj, orho = horizon_offsets(m)
    cracks = np.array([[c.start[0], c.start[1], c.end[0], c.end[1]] for c in scene.cracks], dtype=float).reshape(-1, 4)
    box = (-W / 2 + i0 * dx, -W / 2 + (i0 + nx) * dx, -L / 2 + j0 * dx, -L / 2 + (j0 + ny) * dx)
    layered = {e: layers[e] > 0 for e in layers}
    half_turn = kinds["bottom"] == "half_turn"
    return Layout(scene=scene, symmetry=tuple(symmetry), dx=dx, h=h, delta=delta, nx=nx, ny=ny, i0=i0, j0=j0,
                  kinds=kinds, ii=ii, jj=jj, x=x, rep=rep, sign=sign, rep2=rep2, sign2=sign2, lookup=lookup, lo=lo, n_real=n_real, cell=cell,
                  holes=holes, odi=odi, odj=odj, orho=orho, cracks=cracks,
                  masking=mirrored_cracks(cracks, box, layered, half_turn=half_turn),
                  regions=mirrored_holes(holes, box, layered, half_turn=half_turn))


def _kept_points(scene: Scene, x, ii, jj, nx, ny, n_real, rep, holes, kinds) -> np.ndarray:
    """Which points stay: plate points outside every hole; ghosts whose mirror image stays and that lie
    along the supported part of their edge(s) (a support's ``from``/``to``; the mirror planes of a
    symmetry reduction are whole)."""
    keep = np.ones(x.shape[0], dtype=bool)
    for reg in holes:
        keep[:n_real] &= ~reg.contains(x[:n_real, 0], x[:n_real, 1])
    g = np.arange(n_real, x.shape[0])
    keep[g] = keep[rep[g]]
    for edge, sel, along in (("left", ii < 0, 1), ("right", ii >= nx, 1), ("bottom", jj < 0, 0), ("top", jj >= ny, 0)):
        span = scene.support_span(edge) if kinds.get(edge) not in REDUCTION_KINDS else None
        if span is not None and sel.any():
            c = x[sel, along]
            keep[sel] &= (c >= span[0]) & (c <= span[1])
    return keep


def _remove(keep, ii, jj, x, rep, sign, rep2, sign2, lookup, lo, n_real):
    """Drop the points not kept and renumber (the plate points stay first and row-major).  A clamped ghost
    whose second entry is removed (inside a hole) falls back to the odd copy of its mirror image."""
    new = -np.ones(x.shape[0], dtype=np.int64)
    new[keep] = np.arange(int(keep.sum()))
    cell = new[:n_real].copy()
    if keep.all():
        return ii, jj, x, rep, sign, rep2, sign2, lookup, n_real, cell
    rep = new[rep[keep]]
    assert (rep >= 0).all(), "a kept ghost maps to a removed point"
    rep2, sign2, sign = rep2[keep], sign2[keep].copy(), sign[keep].copy()
    lost = rep2 >= 0
    rep2[lost] = new[rep2[lost]]
    lost &= rep2 < 0
    sign[lost] = np.where(sign2[lost] != 0.0, np.sign(sign[lost]), sign[lost])
    sign2[lost] = 0.0
    lk = lookup.copy()
    ok = lk >= 0
    lk[ok] = new[lk[ok]]
    return ii[keep], jj[keep], x[keep], rep, sign, rep2, sign2, lk, int(keep[:n_real].sum()), cell


def mirrored_holes(holes, box, layered: dict, *, half_turn: bool = False) -> list:
    """The holes and their mirror images in the fictitious layers (as :func:`mirrored_cracks`; with
    ``half_turn`` the bottom layer holds the half-turn images about the origin)."""
    xmin, xmax, ymin, ymax = box
    out = []
    for reg in holes:
        ys = [reg]
        if layered.get("bottom"):
            ys.append(reg.mirrored("x", 0.0).mirrored("y", 0.0) if half_turn else reg.mirrored("y", ymin))
        if layered.get("top"):
            ys.append(reg.mirrored("y", ymax))
        for r in ys:
            out.append(r)
            if layered.get("left"):
                out.append(r.mirrored("x", xmin))
            if layered.get("right"):
                out.append(r.mirrored("x", xmax))
    return out


def crack_tolerance(width: float, length: float) -> float:
    """The orientation tolerance of :func:`bond_cut` for a plate of this size (an area: 1e-12 scale^2)."""
    scale = max(width, length)
    return 1e-12 * scale * scale


def _extent(scene: Scene, symmetry):
    """Cells of the grid, the offset of its first cell in the whole plate, and each edge's condition
    (a mirror plane of a symmetry reduction is an edge of kind ``"symmetry"``, the cut y = 0 of a half-turn
    reduction one of kind ``"half_turn"``)."""
    nx, ny = scene.nx, scene.ny
    kinds = {e: scene.support_kind(e) for e in EDGES}
    i0 = j0 = 0
    if HALF_TURN in symmetry:
        if set(symmetry) - {HALF_TURN}:
            raise ValueError("the half-turn reduction is not combined with mirror planes (both mirrors imply it)")
        if ny % 2:
            raise ValueError("half-turn symmetry needs an even number of cells along the length")
        j0 = ny // 2
        ny -= j0
        kinds["bottom"] = "half_turn"
    if "x" in symmetry:
        if nx % 2:
            raise ValueError("symmetry about x = 0 needs an even number of cells across the width")
        i0 = nx // 2
        nx -= i0
        kinds["left"] = "symmetry"
    if "y" in symmetry:
        if ny % 2:
            raise ValueError("symmetry about y = 0 needs an even number of cells along the length")
        j0 = ny // 2
        ny -= j0
        kinds["bottom"] = "symmetry"
    return nx, ny, i0, j0, kinds


def _points(nx: int, ny: int, layers: dict):
    """Cell indices of all points, the plate's own first (row-major), then the ghosts; the number of
    plate points; the index lookup on the extended grid and its lower corner."""
    i_lo, i_hi = -layers["left"], nx + layers["right"]
    j_lo, j_hi = -layers["bottom"], ny + layers["top"]
    ii, jj = np.meshgrid(np.arange(i_lo, i_hi), np.arange(j_lo, j_hi), indexing="xy")
    ii, jj = ii.ravel(), jj.ravel()
    inside = (ii >= 0) & (ii < nx) & (jj >= 0) & (jj < ny)
    # corner ghosts only where both adjacent edges have layers (they do by construction of the range);
    # meshgrid 'xy' gives j slow, i fast: the plate points come out row-major
    order = np.concatenate([np.flatnonzero(inside), np.flatnonzero(~inside)])
    ii, jj = ii[order].astype(np.int64), jj[order].astype(np.int64)
    n_real = int(inside.sum())
    assert n_real == nx * ny
    lookup = -np.ones((j_hi - j_lo, i_hi - i_lo), dtype=np.int64)
    lookup[jj - j_lo, ii - i_lo] = np.arange(ii.size)
    return ii, jj, n_real, lookup, (i_lo, j_lo)


def _images(rep: np.ndarray, n_real: int, rep2: np.ndarray | None = None):
    """All points mapping to each plate point, the point itself first, then the ghosts whose first entry it is,
    then those whose second entry (``rep2``) it is (CSR: ``img_ptr``, ``img``)."""
    mapped = np.flatnonzero(rep >= 0)
    ghosts = mapped[mapped >= n_real]
    keys = np.concatenate([np.arange(n_real), rep[ghosts]])
    vals = np.concatenate([np.arange(n_real), ghosts])
    if rep2 is not None:
        second = np.flatnonzero(rep2 >= 0)
        keys, vals = np.concatenate([keys, rep2[second]]), np.concatenate([vals, second])
    srt = np.argsort(keys, kind="stable")
    img = vals[srt].astype(np.int64)
    img_ptr = np.zeros(n_real + 1, dtype=np.int64)
    np.add.at(img_ptr, keys + 1, 1)
    return np.cumsum(img_ptr), img


def clip_segment(seg, box):
    """The part of segment (x0, y0, x1, y1) inside the closed box (xmin, xmax, ymin, ymax), or None."""
    x0, y0, x1, y1 = seg
    t = clip_params(x0, y0, x1, y1, *box)
    if t is None:
        return None
    dx, dy = x1 - x0, y1 - y0
    return (x0 + t[0] * dx, y0 + t[0] * dy, x0 + t[1] * dx, y0 + t[1] * dy)


def mirrored_cracks(cracks: np.ndarray, box, layered: dict, *, half_turn: bool = False) -> np.ndarray:
    """Crack segments seen by the families: each crack clipped to the grid's box, plus its mirror
    images in the fictitious layers (a mirrored layer holds the mirror image of the cracked plate, so
    an edge crack continues into it as its own reflection, however far the user let it stick out).
    With ``half_turn`` the bottom layer (the cut y = 0 of a half-turn reduction, whose box is centred in x)
    holds the half-turn images (x, y) -> (-x, -y) instead; the left/right mirrors apply after it.
    Returns (n, 6): the segment's ends and the midpoint of the crack as given (before the clipping), mapped
    with the segment, which :func:`bond_cut`'s side rule for points on an inclined crack's line needs (a
    reduced grid's clipped piece has another midpoint)."""
    xmin, xmax, ymin, ymax = box
    out = []
    for seg in cracks:
        c = clip_segment(tuple(seg), box)
        if c is None:
            continue
        mid = (0.5 * (seg[0] + seg[2]), 0.5 * (seg[1] + seg[3]))
        xs = [lambda x: x]
        ys = [lambda p: p]
        if layered.get("left"):
            xs.append(lambda x: 2 * xmin - x)
        if layered.get("right"):
            xs.append(lambda x: 2 * xmax - x)
        if layered.get("bottom"):
            ys.append((lambda p: (-p[0], -p[1])) if half_turn else (lambda p: (p[0], 2 * ymin - p[1])))
        if layered.get("top"):
            ys.append(lambda p: (p[0], 2 * ymax - p[1]))
        for fy in ys:
            (a0, a1), (b0, b1), (m0, m1) = fy((c[0], c[1])), fy((c[2], c[3])), fy(mid)
            for fx in xs:
                out.append((fx(a0), a1, fx(b0), b1, fx(m0), m1))
    return np.array(out, dtype=float).reshape(-1, 6)


# ------------------------------------------------------------------ kernels
@nb.njit(cache=True, inline="always")
def _orient(ax, ay, bx, by, px, py):
    return (bx - ax) * (py - ay) - (by - ay) * (px - ax)


@nb.njit(cache=True, inline="always")
def line_side(o, along, axis_aligned, tol):
    """The side of a point for :func:`bond_cut`: +1 (left of the canonically oriented crack) or -1, from its
    orientation ``o`` and, for a point on the line (``|o| <= tol``), ``along`` = (point - the crack's midpoint) .
    the crack's canonical direction: left for a crack along an axis; for an inclined one left before the
    midpoint (``along < 0``), right from it on."""
    if o > tol:
        return 1
    if o < -tol:
        return -1
    if axis_aligned or along < 0.0:
        return 1
    return -1


@nb.njit(cache=True, inline="always")
def _crack_frame(cracks, k):
    """Crack ``k`` of ``cracks`` oriented canonically (toward +x, toward +y along the y axis): its ends, its
    direction (not normalised), its midpoint (the crack's as given: columns 4-5 when present,
    :func:`mirrored_cracks`) and whether it lies along an axis."""
    ax, ay, bx, by = cracks[k, 0], cracks[k, 1], cracks[k, 2], cracks[k, 3]
    if bx < ax or (bx == ax and by < ay):  # canonical orientation: the side rule has no direction
        ax, ay, bx, by = bx, by, ax, ay
    if cracks.shape[1] >= 6:
        mx, my = cracks[k, 4], cracks[k, 5]
    else:
        mx, my = 0.5 * (ax + bx), 0.5 * (ay + by)
    ex, ey = bx - ax, by - ay
    return ax, ay, bx, by, ex, ey, mx, my, ex == 0.0 or ey == 0.0


@nb.njit(cache=True)
def on_line_sides(x, cracks, k):
    """The side (+1 left, -1 right of crack ``k`` oriented canonically) that :func:`bond_cut` gives each point of
    ``x`` (n, 2) if it lies on that crack's line (the caller decides which points do)."""
    ax, ay, bx, by, ex, ey, mx, my, axis_aligned = _crack_frame(cracks, k)
    out = np.empty(x.shape[0])
    for i in range(x.shape[0]):
        out[i] = line_side(0.0, (x[i, 0] - mx) * ex + (x[i, 1] - my) * ey, axis_aligned, 1.0)
    return out


@nb.njit(cache=True)
def bond_cut(px, py, qx, qy, cracks, tol):
    """True when the bond p-q crosses any crack segment (``cracks``: rows ``ax, ay, bx, by`` and optionally the
    crack's midpoint ``mx, my`` when the segment is a clipped piece or an image, :func:`mirrored_cracks`; else
    the segment's own midpoint).

    Conventions (symmetric in p and q, so masks are symmetric; independent of the order in which
    the crack's ends are given):
    * a point lying on a crack's line (|orient| <= tol) counts as lying on one side of it.  For a crack
      along an axis: the side to the left of the crack oriented toward +x (toward +y for a crack parallel
      to the y axis): above a horizontal crack, left of a vertical one (mirror symmetry about the
      perpendicular axis is kept).  For an inclined crack (oriented toward +x): the left side before the
      crack's midpoint, the right side from it on, so that the rule is its own image under the half-turn
      about the midpoint (a centred inclined crack through grid points, e.g. at 45 degrees, gives both
      tips the same discrete crack).  Bonds along a crack line between points on the same side stay
      intact, and a point on the crack keeps the bonds to its side (``post.fracture`` puts such points
      on the same face);
    * the crack segment is closed: a bond passing exactly through a crack end is cut.
    """
    for k in range(cracks.shape[0]):
        ax, ay, bx, by, ex, ey, mx, my, axis_aligned = _crack_frame(cracks, k)
        # quick reject on bounding boxes, widened so that round-off cannot reject a bond that the
        # orientation tests (with their tolerance) would cut: sqrt(tol) is a length
        mg = math.sqrt(tol)
        if max(px, qx) < min(ax, bx) - mg or min(px, qx) > max(ax, bx) + mg or \
                max(py, qy) < min(ay, by) - mg or min(py, qy) > max(ay, by) + mg:
            continue
        o1 = _orient(ax, ay, bx, by, px, py)
        o2 = _orient(ax, ay, bx, by, qx, qy)
        s1 = line_side(o1, (px - mx) * ex + (py - my) * ey, axis_aligned, tol)
        s2 = line_side(o2, (qx - mx) * ex + (qy - my) * ey, axis_aligned, tol)
        if s1 == s2:
            continue
        o3 = _orient(px, py, qx, qy, ax, ay)
        o4 = _orient(px, py, qx, qy, bx, by)
        if abs(o3) <= tol or abs(o4) <= tol or (o3 > 0) != (o4 > 0):
            return True
    return False


@nb.njit(cache=True)
def _through_regions(px, py, qx, qy, codes, par, vptr, verts):
    """Does the segment p-q pass through the interior of a region (a hole)? Ellipses (code 0): its distance
    from the centre in the ellipse's unit-circle coordinates is below 1. Polygons (code 1): it crosses an
    edge properly, or one of its quarter points lies inside (the even-odd rule)."""
    for k in range(codes.shape[0]):
        if codes[k] == 0:
            cx, cy, a, b, c, s = par[k, 0], par[k, 1], par[k, 2], par[k, 3], par[k, 4], par[k, 5]
            ux = ((px - cx) * c + (py - cy) * s) / a
            uy = (-(px - cx) * s + (py - cy) * c) / b
            vx = ((qx - cx) * c + (qy - cy) * s) / a
            vy = (-(qx - cx) * s + (qy - cy) * c) / b
            ex, ey = vx - ux, vy - uy
            L2 = ex * ex + ey * ey
            t = 0.0 if L2 == 0.0 else min(1.0, max(0.0, -(ux * ex + uy * ey) / L2))
            dxm, dym = ux + t * ex, uy + t * ey
            if dxm * dxm + dym * dym < 1.0 - 1e-12:
                return True
            continue
        n = vptr[k + 1] - vptr[k]
        for e in range(n):
            ax, ay = verts[vptr[k] + e, 0], verts[vptr[k] + e, 1]
            bx, by = verts[vptr[k] + (e + 1) % n, 0], verts[vptr[k] + (e + 1) % n, 1]
            o1 = _orient(ax, ay, bx, by, px, py)
            o2 = _orient(ax, ay, bx, by, qx, qy)
            o3 = _orient(px, py, qx, qy, ax, ay)
            o4 = _orient(px, py, qx, qy, bx, by)
            if o1 * o2 < 0.0 and o3 * o4 < 0.0:
                return True
        for f in (0.25, 0.5, 0.75):
            sx, sy = px + f * (qx - px), py + f * (qy - py)
            inside = False
            for e in range(n):
                ax, ay = verts[vptr[k] + e, 0], verts[vptr[k] + e, 1]
                bx, by = verts[vptr[k] + (e + 1) % n, 0], verts[vptr[k] + (e + 1) % n, 1]
                if (ay > sy) != (by > sy):
                    xi = ax + (sy - ay) * (bx - ax) / (by - ay)
                    if sx < xi:
                        inside = not inside
            if inside:
                return True
    return False


@nb.njit(cache=True)
def _families(ii, jj, x, lookup, i_lo, j_lo, odi, odj, cracks, tol, codes, par, vptr, verts):
    """Families in CSR (ptr, fam_j, fam_off) and the number of broken bonds per point.  ``codes`` is ``None``
    for a plate without holes: Numba then prunes the region test (:func:`_through_regions`) at compile time."""
    n = ii.shape[0]
    no = odi.shape[0]
    ni, nj = lookup.shape[1], lookup.shape[0]
    counts = np.zeros(n + 1, dtype=np.int64)
    n_broken = np.zeros(n, dtype=np.int64)
    # pass 1: count
    for p in range(n):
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
        counts[p + 1] = c
        n_broken[p] = nbk
    ptr = counts        # in place: the cumulative sum (np.cumsum would compile one more Numba helper)
    for p in range(n):
        ptr[p + 1] += ptr[p]
    fam_j = np.empty(ptr[n], dtype=np.int32)
    fam_off = np.empty(ptr[n], dtype=np.int16)
    # pass 2: fill; a point none of whose bonds pass 1 found cut (most of them) needs no cut test again
    for p in range(n):
        b = ptr[p]
        tested = n_broken[p] > 0
        for o in range(no):
            gi = ii[p] + odi[o] - i_lo
            gj = jj[p] + odj[o] - j_lo
            if gi < 0 or gj < 0 or gi >= ni or gj >= nj:
                continue
            q = lookup[gj, gi]
            if q < 0:
                continue
            cut = tested and cracks.shape[0] > 0 and bond_cut(x[p, 0], x[p, 1], x[q, 0], x[q, 1], cracks, tol)
            if tested and not cut and codes is not None:
                cut = _through_regions(x[p, 0], x[p, 1], x[q, 0], x[q, 1], codes, par, vptr, verts)
            if cut:
                continue
            fam_j[b] = q
            fam_off[b] = o
            b += 1
    return ptr, fam_j, fam_off, n_broken
