"""Independent pure-NumPy reference of the OSPD flat-shell energy (no numba, no package kernels).

Written from shared/model-notes.md (sections 1-4) and the docstring of ``pd_implicit.core.stiffness``, using
only the grid's plain arrays (positions, families, offset tables, rep/sign) and the correction factors
``fac`` / ``mu``.  Nothing here calls the package's numba kernels: the ellipse rule, the stretches, the
shear strain and the boundary map ``u_all = P u_free`` are re-derived here.

Two independent code paths are provided:

* :func:`reference_stiffness` builds the energy as linear maps in the ALL-point space
  (dilatations ``theta = B u_all``, bond stretches ``s = S u_all``, shear strains ``g = G u_all``;
  S and G stored sparse only for speed), forms the dense ``K_all`` = Hessian of the quadratic form
  and returns the dense ``P^T K_all P``;
* :func:`point_energy_density` / :func:`energy` evaluate the energy directly from displacements
  (elementwise formulas on bond arrays, batched over trailing axes), for finite differences and for
  the uniform-field (surface-correction) checks.

:func:`exact_bond_cut` is an exact-arithmetic (``fractions.Fraction``) crack test with the
conventions documented in ``pd_implicit.core.grid.bond_cut``.
"""
from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import scipy.sparse as sp

#: components (columns of the 5-DOF layout u, v, w, theta_x, theta_y) of each block
BLOCKS = {"in_plane": (0, 1), "out_of_plane": (2, 3, 4)}


# ------------------------------------------------------------------ bonds and factors
def plate_bonds(grid):
    """(k, j, o) arrays of every bond k->j in the family of a PLATE point k (ghosts carry no energy)."""
    n_all = grid.x.shape[0]
    owner = np.repeat(np.arange(n_all), np.diff(grid.fam_ptr))
    keep = owner < grid.n_real
    return owner[keep], grid.fam_j[keep].astype(np.int64), grid.fam_off[keep].astype(np.int64)


def opposite_end(grid, k, j):
    """For bonds k->j of plate points: the point m = 2 x_k - x_j if k has a bond to it, else -1 (found by
    position among k's family, not through the offset tables).  The second-order shear strain
    ``gamma = (w_j - w_k)/xi - (thbar_k + thbar_j)/2 + (thbar_j - 2 thbar_k + thbar_m)/12`` uses it."""
    n_all = grid.x.shape[0]
    owner = np.repeat(np.arange(n_all), np.diff(grid.fam_ptr))
    cell = np.rint(grid.x / grid.dx * 2).astype(np.int64)       # half-spacing units: exact for grid positions
    where = {(int(a), int(cx), int(cy)): int(b) for a, b, (cx, cy) in zip(owner, grid.fam_j, cell[grid.fam_j])}
    target = 2 * cell[k] - cell[j]
    return np.array([where.get((int(a), int(cx), int(cy)), -1) for a, (cx, cy) in zip(k, target)], dtype=np.int64)


def upsilon(xi, delta, dx):
    """Linear volume correction, Eq. 27 with r = dx/2: 1 inside delta - r, linear to 0 at delta + r."""
    r = 0.5 * dx
    return np.where(xi <= delta - r, 1.0, np.clip((delta + r - xi) / (2 * r), 0.0, 1.0))


def bond_geometry(grid, k, j):
    """(xi, c, s, V) of bonds k->j, recomputed from the point positions (not the offset tables)."""
    dxy = grid.x[j] - grid.x[k]
    xi = np.hypot(dxy[:, 0], dxy[:, 1])
    V = grid.h * grid.dx * grid.dx * upsilon(xi, grid.delta, grid.dx)
    return xi, dxy[:, 0] / xi, dxy[:, 1] / xi, V


def ellipse_factor(fac, mu, k, j, col, c, s):
    """Bond factor of kind col (0 D, 2 S, 4 T) in the energy of point k on bond k->j.

    Six columns (Dx, Dy, Sx, Sy, Tx, Ty): Eq. 26 with the averaged principal values
    g = (1 - mu) g_k + mu g_j (mu = 0: the point's own).  Eleven columns (the "moments" scheme,
    layout D_cc, D_cs, D_ss, S_c4, S_c3s, S_c2s2, S_cs3, S_s4, T_cc, T_cs, T_ss): the polynomial in
    (c, s) of the point's coefficients, averaged the same way.
    """
    if fac.shape[1] == 6:
        gx = (1.0 - mu) * fac[k, col] + mu * fac[j, col]
        gy = (1.0 - mu) * fac[k, col + 1] + mu * fac[j, col + 1]
        return (c * c / (gx * gx) + s * s / (gy * gy)) ** -0.5
    assert fac.shape[1] == 11

    def poly(p):
        if col == 2:
            mono = (c**4, c**3 * s, c**2 * s**2, c * s**3, s**4)
            return sum(fac[p, 3 + i] * mono[i] for i in range(5))
        o = 0 if col == 0 else 8
        return fac[p, o] * c * c + fac[p, o + 1] * c * s + fac[p, o + 2] * s * s

    return (1.0 - mu) * poly(k) + mu * poly(j) if mu else poly(k)


def block_constants(consts, block):
    if block == "in_plane":
        return consts.a_ip, consts.b_ip, consts.d, 0.0
    return consts.a_b, consts.b_b, consts.d, consts.C_s


# ------------------------------------------------------------------ boundary map
def prolongation(grid, block):
    """Dense P (n_all*nc, n_real*nc): u_all = P u_free, from rep/sign, point-major DOFs."""
    comps = BLOCKS[block]
    nc = len(comps)
    n_all = grid.x.shape[0]
    P = np.zeros((n_all * nc, grid.n_real * nc))
    for p in range(n_all):
        r = int(grid.rep[p])
        if r < 0:
            continue
        for a, comp in enumerate(comps):
            P[p * nc + a, r * nc + a] = grid.sign[p, comp]
        r2 = int(grid.rep2[p])
        if r2 >= 0:     # a clamped ghost's second entry
            for a, comp in enumerate(comps):
                P[p * nc + a, r2 * nc + a] += grid.sign2[p, comp]
    return P


def expand(grid, u_free5):
    """u_all (n_all, 5, ...) from plate-point values (n_real, 5, ...) by the mirror/fixed map."""
    u_free5 = np.asarray(u_free5, dtype=float)
    rep = grid.rep
    out = np.zeros((grid.x.shape[0],) + u_free5.shape[1:])
    ok = rep >= 0
    sgn = grid.sign[ok]
    sgn = sgn.reshape(sgn.shape + (1,) * (u_free5.ndim - 2))
    out[ok] = sgn * u_free5[rep[ok]]
    ok2 = grid.rep2 >= 0
    sgn2 = grid.sign2[ok2].reshape(grid.sign2[ok2].shape + (1,) * (u_free5.ndim - 2))
    out[ok2] += sgn2 * u_free5[grid.rep2[ok2]]
    return out


# ------------------------------------------------------------------ path 1: dense linear maps
def reference_stiffness(grid, consts, fac, mu, block, *, return_all=False, dilatation=True):
    """K_ref = P^T K_all P (dense), K_all = Hessian of Pi in the all-point space of one block.

    ``dilatation=False`` drops the a theta^2 term and keeps the trapezoid shear strain (the bond-only operator)."""
    comps = BLOCKS[block]
    nc = len(comps)
    n_all = grid.x.shape[0]
    N = n_all * nc
    a, b, d, cs = block_constants(consts, block)
    if not dilatation:
        a = 0.0
    A = grid.dx * grid.dx
    k, j, o = plate_bonds(grid)
    xi, c, s, V = bond_geometry(grid, k, j)
    nb_ = k.size
    rows = np.arange(nb_)

    def linear_map(entries):
        """Sparse (n_bonds, N) matrix from (point, local component, coefficient per bond) triples
        (duplicates are summed); only a storage choice: the products below are exact the same."""
        r = np.concatenate([rows for _ in entries])
        cidx = np.concatenate([p * nc + comp for p, comp, _ in entries])
        val = np.concatenate([np.broadcast_to(v, (nb_,)) for _, _, v in entries])
        return sp.csr_matrix((val, (r, cidx)), shape=(nb_, N))

    if block == "in_plane":
        # s_ip = ((u_j - u_k) c + (v_j - v_k) s) / xi      (model notes section 1)
        S = linear_map([(j, 0, c / xi), (j, 1, s / xi), (k, 0, -c / xi), (k, 1, -s / xi)])
    else:
        # s_b = (-(thy_j - thy_k) c + (thx_j - thx_k) s) / xi;  local comps: 0 w, 1 theta_x, 2 theta_y
        S = linear_map([(j, 1, s / xi), (j, 2, -c / xi), (k, 1, -s / xi), (k, 2, c / xi)])
    GD = ellipse_factor(fac, mu, k, j, 0, c, s)
    GS = ellipse_factor(fac, mu, k, j, 2, c, s)
    GT = ellipse_factor(fac, mu, k, j, 4, c, s)
    # theta_k = d sum_j G_D s_kj V_j  -> B = R diag(d G_D V) S, R sums bonds into their owner k
    R = sp.csr_matrix((np.ones(nb_), (k, rows)), shape=(grid.n_real, nb_))
    B = (R @ sp.diags(d * GD * V) @ S).toarray()
    wS = b * GS * xi * V
    K_all = 2.0 * A * (a * (B.T @ B) + (S.T @ sp.diags(wS) @ S).toarray())
    if block == "out_of_plane":
        # gamma = (w_j - w_k)/xi - (thbar_k + thbar_j)/2,  thbar = -theta_y c + theta_x s
        entries = [(j, 0, 1.0 / xi), (k, 0, -1.0 / xi),
                   (k, 1, -0.5 * s), (j, 1, -0.5 * s), (k, 2, 0.5 * c), (j, 2, 0.5 * c)]
        c2 = getattr(consts, "shear_second_difference", 1.0 / 12.0)
        if c2 > 0 and dilatation:
            # + (thbar_j - 2 thbar_k + thbar_m) / 12 where k has the opposite bond k->m (m = 2k - j); the bond-only
            # operator (dilatation=False) keeps the trapezoid strain: its stencil is one horizon
            m = opposite_end(grid, k, j)
            has = m >= 0
            c2 = np.where(has, c2, 0.0)
            mm = np.where(has, m, k)            # a zero coefficient where there is no m
            entries += [(j, 1, c2 * s), (j, 2, -c2 * c), (k, 1, -2 * c2 * s), (k, 2, 2 * c2 * c),
                        (mm, 1, c2 * s), (mm, 2, -c2 * c)]
        G = linear_map(entries)
        wT = 0.25 * cs * GT * xi * V
        K_all += 2.0 * A * (G.T @ sp.diags(wT) @ G).toarray()
    P = prolongation(grid, block)
    K = P.T @ K_all @ P
    if return_all:
        return K, K_all, P
    return K


# ------------------------------------------------------------------ path 2: direct energy
def point_energy_density(grid, consts, fac, mu, u_all5, blocks=("in_plane", "out_of_plane")):
    """Energy per unit area of every plate point, split into terms.

    ``u_all5``: (n_all, 5, ...) displacements of ALL points (trailing axes are a batch).
    Returns a dict of arrays of shape (n_real, ...), computed elementwise on bonds: 'ip' (W_ip) and
    'theta_ip' for the in-plane block, 'b' (W_b), 's' (W_s) and 'theta_b' for the out-of-plane one.
    """
    U = np.asarray(u_all5, dtype=float)
    k, j, o = plate_bonds(grid)
    xi0, c0, s0, V0 = bond_geometry(grid, k, j)
    ex = (slice(None),) + (None,) * (U.ndim - 2)
    xi, c, s, V = xi0[ex], c0[ex], s0[ex], V0[ex]
    GD = ellipse_factor(fac, mu, k, j, 0, c0, s0)[ex]
    GS = ellipse_factor(fac, mu, k, j, 2, c0, s0)[ex]
    GT = ellipse_factor(fac, mu, k, j, 4, c0, s0)[ex]
    u, v, w, tx, ty = (U[:, q] for q in range(5))

    # summation of bond values into their owner point (a 0/1 sparse matrix; fast for batches)
    R = sp.csr_matrix((np.ones(k.size), (k, np.arange(k.size))), shape=(grid.n_real, k.size))

    def per_point(vals):
        return (R @ vals.reshape(vals.shape[0], -1)).reshape((grid.n_real,) + vals.shape[1:])

    out = {}
    if "in_plane" in blocks:
        s_ip = ((u[j] - u[k]) * c + (v[j] - v[k]) * s) / xi
        out["theta_ip"] = th_ip = consts.d * per_point(GD * s_ip * V)
        out["ip"] = consts.a_ip * th_ip**2 + consts.b_ip * per_point(GS * s_ip**2 * xi * V)
    if "out_of_plane" in blocks:
        s_b = (-(ty[j] - ty[k]) * c + (tx[j] - tx[k]) * s) / xi
        thbar_k = -ty[k] * c + tx[k] * s
        thbar_j = -ty[j] * c + tx[j] * s
        gam = (w[j] - w[k]) / xi - 0.5 * (thbar_k + thbar_j)
        c2 = getattr(consts, "shear_second_difference", 1.0 / 12.0)
        if c2 > 0:
            m0 = opposite_end(grid, k, j)
            has = (m0 >= 0)[ex]
            mm = np.where(m0 >= 0, m0, k)
            thbar_m = -ty[mm] * c + tx[mm] * s
            gam = gam + np.where(has, c2 * (thbar_j - 2 * thbar_k + thbar_m), 0.0)
        out["theta_b"] = th_b = consts.d * per_point(GD * s_b * V)
        out["b"] = consts.a_b * th_b**2 + consts.b_b * per_point(GS * s_b**2 * xi * V)
        out["s"] = 0.25 * consts.C_s * per_point(GT * gam**2 * xi * V)
    return out


def energy(grid, consts, fac, mu, block, u_free):
    """Pi(u_free) of one block; ``u_free`` (n_real*nc, ...) point-major, trailing axes = batch."""
    comps = BLOCKS[block]
    nc = len(comps)
    u_free = np.asarray(u_free, dtype=float)
    batch = u_free.shape[1:]
    U5 = np.zeros((grid.n_real, 5) + batch)
    U5[:, list(comps)] = u_free.reshape((grid.n_real, nc) + batch)
    W = point_energy_density(grid, consts, fac, mu, expand(grid, U5), blocks=(block,))
    dens = W["ip"] if block == "in_plane" else W["b"] + W["s"]
    return grid.dx * grid.dx * dens.sum(axis=0)


def fd_hessian(fun, n, h=1.0, chunk=4096):
    """Central-difference Hessian of a scalar function of n variables (batched fun(U (n, m)) -> (m,)).

    H_ij = [f(h e_i + h e_j) - f(h e_i - h e_j) - f(-h e_i + h e_j) + f(-h e_i - h e_j)] / (4 h^2),
    about u = 0 (exact for a quadratic up to round-off; the step only scales).
    """
    iu, ju = np.triu_indices(n)
    H = np.zeros((n, n))
    for lo in range(0, iu.size, chunk):
        ii, jj = iu[lo:lo + chunk], ju[lo:lo + chunk]
        m = ii.size
        cols = np.arange(m)
        acc = np.zeros(m)
        for si, sj, w in ((1, 1, 1), (1, -1, -1), (-1, 1, -1), (-1, -1, 1)):
            U = np.zeros((n, m))
            np.add.at(U, (ii, cols), si * h)
            np.add.at(U, (jj, cols), sj * h)
            acc += w * fun(U)
        H[ii, jj] = acc / (4 * h * h)
    return H + np.triu(H, 1).T


# ------------------------------------------------------------------ exact crack test
def _orient(a, b, p):
    return (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])


def exact_bond_cut(p, q, cracks):
    """Exact (Fraction) bond test with the conventions of ``discretization.bond_cut``:

    * the crack is first oriented toward +x (toward +y when parallel to the y axis), so the result does
      not depend on the order of its ends;
    * side of a point = sign of its orientation w.r.t. the crack line; a point ON the line counts as the
      positive (left) side for a crack along an axis, and for an inclined crack as the left side before
      the crack's midpoint ((point - midpoint) . direction < 0) and the right side from it on (the midpoint
      of the crack as given: a third item of the crack, else the segment's own); a bond whose ends have the
      same side is intact;
    * otherwise, when the bond is not parallel to the crack, its closed segment meets the crack's line in
      exactly one point X and the bond is cut when X lies on the CLOSED crack segment (a bond through a crack
      end is cut); a bond along the crack's line (both ends on it, on either side of the midpoint) is cut.
    ``p``, ``q``: pairs of Fractions (or ints); ``cracks``: iterable of ((ax, ay), (bx, by)[, (mx, my)]).
    No division: every comparison is exact.
    """
    for crack in cracks:
        a, b = crack[0], crack[1]
        mid = crack[2] if len(crack) > 2 else ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2)
        if b[0] < a[0] or (b[0] == a[0] and b[1] < a[1]):
            a, b = b, a
        ex, ey = b[0] - a[0], b[1] - a[1]
        inclined = ex != 0 and ey != 0

        def side(pt):
            o = _orient(a, b, pt)
            if o != 0:
                return o > 0
            return not inclined or (pt[0] - mid[0]) * ex + (pt[1] - mid[1]) * ey < 0

        if side(p) == side(q):
            continue
        # solve a + t (b - a) = p + u (q - p) exactly (Cramer)
        fx, fy = q[0] - p[0], q[1] - p[1]
        det = ex * (-fy) - ey * (-fx)
        if det == 0:                             # along the crack's line, the ends on either side of the midpoint
            return True
        rx, ry = p[0] - a[0], p[1] - a[1]
        t_num = rx * (-fy) - ry * (-fx)          # t = t_num / det
        u_num = ex * ry - ey * rx                # u = u_num / det
        if det < 0:
            det, t_num, u_num = -det, -t_num, -u_num
        assert 0 <= u_num <= det                 # follows from opposite sides
        if 0 <= t_num <= det:
            return True
    return False


def exact_families(grid, cracks_float):
    """Brute-force families over all points: the set of (p, q) with 0 < |ij_q - ij_p| < m + 1/2
    (positive volume factor, Eq. 27) not cut by any crack (exact arithmetic on the float inputs)."""
    m = Fraction(grid.delta / grid.dx)
    lim = (m + Fraction(1, 2)) ** 2
    ij = [tuple(int(t) for t in row) for row in grid.ij]
    where = {v: idx for idx, v in enumerate(ij)}
    X = [(Fraction(float(x)), Fraction(float(y))) for x, y in grid.x]
    C = [((Fraction(float(c[0])), Fraction(float(c[1]))), (Fraction(float(c[2])), Fraction(float(c[3]))))
         + (((Fraction(float(c[4])), Fraction(float(c[5]))),) if len(c) > 5 else ())
         for c in cracks_float]
    R = int(math.ceil(float(m) + 0.5))
    offs = [(di, dj) for di in range(-R, R + 1) for dj in range(-R, R + 1)
            if 0 < di * di + dj * dj < lim]
    fam = {}
    broken = {}
    for p, (i, jj) in enumerate(ij):
        keep = set()
        nbk = 0
        for di, dj in offs:
            q = where.get((i + di, jj + dj))
            if q is None:
                continue
            if C and exact_bond_cut(X[p], X[q], C):
                nbk += 1
            else:
                keep.add(q)
        fam[p] = keep
        broken[p] = nbk
    return fam, broken, len(offs)


# ------------------------------------------------------------------ symmetry-reduced grids
def symmetric_grid(full_scene, axes):
    """Grid of the part x > 0 (axis "x") and/or y > 0 (axis "y") of ``full_scene`` with symmetry planes
    on the cut edges.  Supports both build_grid APIs: ``symmetry=axes`` (the grid keeps full-plate
    coordinates and the scene's cracks) and the older ``mirror={"left"/"bottom": "symmetry"}`` on a
    reduced scene (cracks shifted with the plate centre, so they still continue across the planes)."""
    import dataclasses
    import inspect

    from pd_implicit.core.grid import build_grid
    from pd_implicit.scene import Crack

    params = inspect.signature(build_grid).parameters
    if "symmetry" in params:
        return build_grid(full_scene, symmetry=tuple(axes))
    W, L = full_scene.plate.width, full_scene.plate.length
    sx = W / 4 if "x" in axes else 0.0
    sy = L / 4 if "y" in axes else 0.0
    plate = dataclasses.replace(full_scene.plate, width=W / 2 if "x" in axes else W,
                                length=L / 2 if "y" in axes else L)
    cracks = tuple(Crack((c.start[0] - sx, c.start[1] - sy), (c.end[0] - sx, c.end[1] - sy))
                   for c in full_scene.cracks)
    drop = {"left"} if "x" in axes else set()
    drop |= {"bottom"} if "y" in axes else set()
    supports = tuple(s for s in full_scene.supports if s.edge not in drop)
    reduced = dataclasses.replace(full_scene, plate=plate, cracks=cracks, supports=supports)
    mirror = {e: "symmetry" for e in drop}
    return build_grid(reduced, mirror=mirror)
