"""Prototype (issue 28): other clamped layers for the nu = 0 strip clamped top and bottom, measured.

Pure NumPy/SciPy after tests/reference.py (the same energy terms, written sparse): the points are the plate, the
clamped layers (depth 1..R rows beyond the edge) and a second layer behind them (depth R+1..2R), all with complete
families.  Every ghost's displacements come from a map P of the plate values, extended to any depth: the package's
(w the quadratic of pd_implicit.core.ghosts.clamped_weights, the rotations odd; optionally the quadratic on the
rotations at some depths), a symmetry plane (w even, theta_x odd, theta_y even) or the simply supported mirror.  The
energy is the plate points' energies plus ``alpha`` times the first layer's (the second layer carries none), K = P^T
K_all P (``alpha = 0`` with the package's map is the package's K: checked against its assembler, printed).
``support``: the symmetry plane plus the line support w = 0 on the edge, w of the first row eliminated by the
polynomial through the first rows ("even2": c + b d^2 through 2 rows; "one2", "one3": c + a d (+ b d^2) through
2 or 3 rows), i.e. a linear constraint on the energy of an exact mirror.  ``free_edge``: no layer (the free edge's
surface factors), w, theta_x and theta_y of the first row from the one-sided polynomial through 2 or 3 rows.
``collocation``: not an energy, the plate points' rows of the alpha = 1 energy's Hessian times P (each plate
equation the interior one of the body extended by the map; a non-symmetric K); ``symcol``: its symmetric part, the
Hessian of the energy ``E(u) = 1/2 sum_plate u_i . (K_all P u)_i`` (added 2026-12-25).  ``horizon``, ``cos_load``,
``sin_k``: the horizon and two loads that separate the boundary's error from the interior operator's.  Prints the
centre-w error against the clamped-clamped (simply supported) Timoshenko beam (tests/test_closed_form.py) at
span/20, /40, /80, /160; docs/model.md ("clamped") quotes the numbers.

    PYTHONPATH=$PWD python3 validation/clamped_ghost_energy.py [L/h ...] [--only=NAME_PART]   (about 40 min for 20 4 100)
"""
from __future__ import annotations

import dataclasses
import sys

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

sys.path.insert(0, "tests")
import reference as ref  # noqa: E402
from test_closed_form import E, KS, beam_clamped_pressure, beam_ss_pressure, centre_index, scene_text  # noqa: E402

from pd_implicit.core.ghosts import clamped_weights  # noqa: E402
from pd_implicit.core.grid import horizon_offsets, volume_factor  # noqa: E402
from pd_implicit.core.stiffness import assemble  # noqa: E402
from pd_implicit.core.system import block_system, discretize  # noqa: E402
from pd_implicit.scene import load_scene_text  # noqa: E402

L, W = 2.0, 0.5


def strip_system(n, h, alpha, check=False, ghost_load=False, support=None, ss=False, rot_quad=(), cos_load=False,
                 sin_k=0, horizon=None, collocation=False, free_edge=0, symcol=False):
    """Centre-w error of the strip at span/n, thickness h (module docstring; ``cos_load``: p cos(2 pi s / L) on
    the clamped strip, ``sin_k``: p sin(k pi s / L) on the simply supported one, the error at the largest w)."""
    edge_kind = "simply_supported" if ss else "clamped"
    scene = load_scene_text(scene_text(width=W, length=L, thickness=h, nu=0.0, spacing=L / n, horizon=horizon,
                                       supports=[("bottom", edge_kind), ("top", edge_kind)],
                                       loads=[("pressure", None, 1.0)]))
    model = discretize(scene, symmetry=False)
    g, fac0, mu, cs = model.grid, model.factors, model.mu, model.consts
    if free_edge:       # the surface factors of the strip with free top and bottom edges (no layer)
        free = dataclasses.replace(scene, supports=())
        mf = discretize(free, symmetry=False, held=False)
        assert mf.grid.n_real == g.n_real and np.array_equal(mf.grid.ij[:g.n_real], g.ij[:g.n_real])
        fac0 = np.concatenate([mf.factors[:g.n_real], fac0[g.n_real:]])
    nx, ny, dx, m = g.nx, g.ny, g.dx, g.delta / g.dx
    R = int(np.ceil(m + 0.5)) - 1                      # rows of a layer
    # points: columns 0..nx-1, rows -2R..ny-1+2R (plate rows 0..ny-1); the plate's order is the grid's
    gi = [(a, b) for a in range(nx) for b in range(-2 * R, ny + 2 * R) if not 0 <= b < ny]
    ii = np.concatenate([g.ij[:g.n_real, 0], [a for a, _ in gi]]).astype(np.int64)
    jj = np.concatenate([g.ij[:g.n_real, 1], [b for _, b in gi]]).astype(np.int64)
    depth = np.where(jj < 0, -jj, np.where(jj >= ny, jj - ny + 1, 0))
    N = ii.size
    look = {(a, b): q for q, (a, b) in enumerate(zip(ii, jj))}
    # mirror row and the next one inward of every ghost
    mir = np.where(jj < 0, -1 - jj, np.where(jj >= ny, 2 * ny - 1 - jj, jj))
    inw = np.where(jj < 0, mir + 1, mir - 1)
    x = np.stack([-W / 2 + (ii + 0.5) * dx, -L / 2 + (jj + 0.5) * dx], axis=1)
    fac = np.array([fac0[look[(a, b)]] if d == 0 else fac0[look[(a, c)]] for a, b, c, d in zip(ii, jj, mir, depth)])
    # boundary map P (3 comps: w, theta_x, theta_y), point-major
    rows, cols, vals = [], [], []
    l1, l2 = clamped_weights(np.maximum(depth - 0.5, 0.5))
    for q in range(N):
        if depth[q] == 0:
            for a in range(3):
                rows.append(3 * q + a), cols.append(3 * q + a), vals.append(1.0)
            continue
        r1, r2 = look[(ii[q], mir[q])], look[(ii[q], inw[q])]
        if support is not None or ss:     # a mirror: the symmetry plane's signs, or the simply supported ones
            rows += [3 * q, 3 * q + 1, 3 * q + 2]
            cols += [3 * r1, 3 * r1 + 1, 3 * r1 + 2]
            vals += [-1.0, 1.0, -1.0] if ss else [1.0, -1.0, 1.0]
            continue
        rows += [3 * q, 3 * q, 3 * q + 1, 3 * q + 2]
        cols += [3 * r1, 3 * r2, 3 * r1 + 1, 3 * r1 + 2]
        vals += [l1[q], l2[q], -1.0, -1.0]
        if depth[q] in rot_quad:       # the rotations' quadratic too, at these depths
            vals[-2:] = [l1[q], l1[q]]
            rows += [3 * q + 1, 3 * q + 2]
            cols += [3 * r2 + 1, 3 * r2 + 2]
            vals += [l2[q], l2[q]]
    P = sp.csr_matrix((vals, (rows, cols)), shape=(3 * N, 3 * g.n_real))
    # bonds of the energy owners (plate and layer 1), complete families
    di, dj, rho = horizon_offsets(m)
    k, j = [], []
    for q in np.flatnonzero(depth <= (0 if free_edge else R)):
        for a, b in zip(ii[q] + di, jj[q] + dj):
            t = look.get((a, b))
            if t is not None and not (free_edge and depth[t] > 0):
                k.append(q), j.append(t)
    k, j = np.array(k), np.array(j)
    wk = np.where(depth[k] == 0, 1.0, alpha)           # the owner's weight
    owners = np.where(depth <= R, np.where(depth == 0, 1.0, alpha), 0.0)
    dxy = x[j] - x[k]
    xi = np.hypot(dxy[:, 0], dxy[:, 1])
    c, s = dxy[:, 0] / xi, dxy[:, 1] / xi
    V = g.h * dx * dx * volume_factor(xi, g.delta, dx)
    nb = k.size
    br = np.arange(nb)

    def lin(entries):
        return sp.csr_matrix((np.concatenate([np.broadcast_to(v, (nb,)) for *_, v in entries]),
                              (np.concatenate([br] * len(entries)),
                               np.concatenate([3 * p + comp for p, comp, _ in entries]))), shape=(nb, 3 * N))

    S = lin([(j, 1, s / xi), (j, 2, -c / xi), (k, 1, -s / xi), (k, 2, c / xi)])
    G = lin([(j, 0, 1.0 / xi), (k, 0, -1.0 / xi), (k, 1, -0.5 * s), (j, 1, -0.5 * s), (k, 2, 0.5 * c),
             (j, 2, 0.5 * c)])
    GD, GS, GT = (ref.ellipse_factor(fac, mu, k, j, col, c, s) for col in (0, 2, 4))
    Rsum = sp.csr_matrix((np.ones(nb), (k, br)), shape=(N, nb))
    B = Rsum @ sp.diags(cs.d * GD * V) @ S
    A = dx * dx
    K_all = 2 * A * (cs.a_b * (B.T @ sp.diags(owners) @ B) + S.T @ sp.diags(wk * cs.b_b * GS * xi * V) @ S
                     + G.T @ sp.diags(wk * 0.25 * cs.C_s * GT * xi * V) @ G)
    K = (P.T @ K_all @ P).tocsc()
    if collocation:     # the extended energy's rows of the plate points (non-symmetric)
        K = (K_all.tocsr()[:3 * g.n_real] @ P).tocsc()
        if symcol:      # its symmetric part: the Hessian of E(u) = 1/2 u . (K_all P u)_plate (2026-12-25)
            K = (0.5 * (K + K.T)).tocsc()
    f = block_system(model, "out_of_plane").f
    sy = g.x[:g.n_real, 1] + L / 2
    if sin_k or cos_load:
        f = f.copy()
        f[0::3] *= np.sin(sin_k * np.pi * sy / L) if sin_k else np.cos(2 * np.pi * sy / L)
    if ghost_load:          # the pressure on the weighted ghosts too (their share of the extended body's load)
        f_all = np.zeros(3 * N)
        f_all[0::3] = np.where(depth == 0, 0.0, owners) * f[0::3].max()
        f = f + P.T @ f_all
    if check:
        K0 = assemble(g, cs, fac0, mu, "out_of_plane")
        print(f"  |K - assemble| / |K| = {abs(K - K0).max() / abs(K0).max():.2e}")
    Q = None
    if free_edge or support is not None:
        # u = 0 on the edge: the first row's w (line support) or all three (free edge) from the polynomial through
        # the first rows ("one": c + a d + ..., "even": c + b d^2 + ...), u(0) = y . u(d)
        kind, npts = ("one", free_edge) if free_edge else (support[:-1], int(support[-1]))
        d = np.arange(npts) + 0.5
        y = np.linalg.solve(np.array([d ** (p if kind == "one" else 2 * p) for p in range(npts)]), np.eye(npts)[0])
        comps = (0, 1, 2) if free_edge else (0,)
        first = np.flatnonzero((jj == 0) | (jj == ny - 1))
        keep = np.setdiff1d(np.arange(3 * g.n_real), np.concatenate([3 * first + a for a in comps]))
        rows, cols, vals = list(keep), list(keep), [1.0] * keep.size
        for q in first:
            for r, cf in enumerate(-y[1:] / y[0]):
                t = look[(ii[q], jj[q] + (1 + r if jj[q] == 0 else -1 - r))]
                rows += [3 * q + a for a in comps]
                cols += [3 * t + a for a in comps]
                vals += [cf] * len(comps)
        Q = sp.csr_matrix((vals, (rows, cols)), shape=(3 * g.n_real, 3 * g.n_real))[:, keep]
        K, f = (Q.T @ K @ Q).tocsc(), Q.T @ f
    u = spla.spsolve(K, f)
    if Q is not None:
        u = Q @ u
    pts = g.x[:g.n_real]
    wr = (beam_ss_pressure if ss else beam_clamped_pressure)(pts[:, 1], L, h)
    kc = centre_index(pts)
    D, kGh = E * h**3 / 12, KS * E / 2 * h     # Timoshenko beam, nu = 0: D w_ssss = p - (D / kGh) p_ss
    if cos_load:            # clamped-clamped: w = (cos(2 pi s / L) - 1) ((L / 2 pi)^4 / D + (L / 2 pi)^2 / kGh)
        wr = (np.cos(2 * np.pi * sy / L) - 1) * ((L / 2 / np.pi) ** 4 / D + (L / 2 / np.pi) ** 2 / kGh)
    if sin_k:               # simply supported: w = sin(q s) (1 / (D q^4) + 1 / (kGh q^2)), q = k pi / L
        q = sin_k * np.pi / L
        wr = np.sin(q * sy) * (1 / (D * q**4) + 1 / (kGh * q**2))
        kc = int(np.argmax(np.abs(wr) - 1e-9 * np.abs(pts[:, 0])))
    return u[3 * kc] / wr[kc] - 1.0


SCHEMES = {     # name: keyword arguments of strip_system
    "package's map (alpha = 0)": dict(alpha=0.0),
    "ghost energies, alpha = 1/2": dict(alpha=0.5),
    "ghost energies, alpha = 1": dict(alpha=1.0),
    "ghost energies, alpha = 1, pressure on the ghosts": dict(alpha=1.0, ghost_load=True),
    "rotations quadratic at depth 1": dict(alpha=0.0, rot_quad=(1,)),
    "rotations quadratic at depths 1, 2": dict(alpha=0.0, rot_quad=(1, 2)),
    "symmetry plane + line support, even2": dict(alpha=0.0, support="even2"),
    "symmetry plane + line support, one2": dict(alpha=0.0, support="one2"),
    "symmetry plane + line support, one3": dict(alpha=0.0, support="one3"),
    "free edge (no layer) + u = 0 on the edge, one-sided line": dict(alpha=0.0, free_edge=2),
    "free edge (no layer) + u = 0 on the edge, one-sided quadratic": dict(alpha=0.0, free_edge=3),
    "simply supported (mirror), alpha = 0": dict(alpha=0.0, ss=True),
    "simply supported (mirror), alpha = 1/2": dict(alpha=0.5, ss=True),
    "collocation (not symmetric): the package's map, the plate rows of the alpha = 1 energy":
        dict(alpha=1.0, collocation=True),
    "collocation, rotations quadratic too": dict(alpha=1.0, collocation=True, rot_quad=(1, 2, 3)),
    "symmetric part of the collocation": dict(alpha=1.0, collocation=True, symcol=True),
    "symmetric part of the collocation, simply supported": dict(alpha=1.0, collocation=True, symcol=True, ss=True),
    "the package's map, horizon 2.015": dict(alpha=0.0, horizon=2.015),
    "simply supported, horizon 2.015": dict(alpha=0.0, horizon=2.015, ss=True),
    "the package's map, horizon 4.015": dict(alpha=0.0, horizon=4.015),
    "simply supported, horizon 4.015": dict(alpha=0.0, horizon=4.015, ss=True),
    "the package's map, p cos(2 pi s / L)": dict(alpha=0.0, cos_load=True),
    "collocation, p cos(2 pi s / L)": dict(alpha=1.0, collocation=True, cos_load=True),
    "simply supported, p sin(pi s / L)": dict(alpha=0.0, ss=True, sin_k=1),
    "simply supported, p sin(2 pi s / L)": dict(alpha=0.0, ss=True, sin_k=2),
}

if __name__ == "__main__":
    args = sys.argv[1:]
    only = [a[len("--only="):] for a in args if a.startswith("--only=")]
    ratios = [float(a) for a in args if not a.startswith("--")] or [20.0]
    for lh in ratios:
        for name, kw in SCHEMES.items():
            if only and not any(o in name for o in only):
                continue
            errs = [strip_system(n, L / lh, check=(n == 20 and kw == dict(alpha=0.0)), **kw) for n in (20, 40, 80, 160)]
            print(f"L/h = {lh:g}, {name}: " + ", ".join(f"{e:+.2%}" for e in errs), flush=True)
