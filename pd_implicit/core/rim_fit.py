"""Bond factors next to a circular hole's rim fitted to Kirsch's exact fields (issue 28, docs/boundaries.md "The rim
fit"; an option, ``PD_IMPLICIT_RIM_FIT=1``, not the model's default).

The straight free edge passes its patch test with the free-edge profile (:mod:`pd_implicit.core.free_edge`); a
circular rim has no uniform traction-free stress.  Its exact traction-free fields are Kirsch's (infinite plate,
plane stress): here the bond-energy factors ``G_S`` (five coefficients a point) of the points within
``3 delta + dx`` of the rim are the solution of a convex QP,

* minimise the squared residual ``K u`` of three of Kirsch's fields on every point a changed factor reaches
  (``4 delta + 2 dx`` from the rim), per point the far-field tension along its tangent, along its radius and along
  the diagonal between (weights 1, ``W2``, ``W2``), plus ``LAMBDA`` times the squared change in bulk units;
* with the bond energy of the local tangential uniaxial stress kept at each changed point (``ENERGY``), and every
  bond factor of a changed point at least ``FLOOR`` of the bulk factor along an axis (or the moments scheme's, where
  that is lower),

solved by ADMM in OSQP's form (one sparse LU; :func:`_solve_admm`) or, ``METHOD=lp``, as the L1 linear program
(HiGHS; did not finish in 600 s at R/dx = 5).  The settings are environment variables ``PD_IMPLICIT_RIM_FIT_<NAME>``
(for studies; the defaults are the measured option).  The fit is computed on a small plate around the hole (same
lattice, spacing, horizon, thickness, Poisson ratio), kept on disk, and copied onto the solved grid point by point (a
symmetry reduction gets the whole plate's factors).  Holes with a crack, a plate edge or another hole within the
small plate keep the moments scheme.  Only the values of the factors differ: K stays the exact Hessian of the
stated energy.
"""
from __future__ import annotations

import functools
import math
import os
import time

import numpy as np
import scipy.sparse as sp

from ..geometry import segment_distance

FLOOR = float(os.environ.get("PD_IMPLICIT_RIM_FIT_FLOOR", "0.2"))
#: the reports of the fits applied in this process (for studies)
LAST: list = []
#: L1 penalty weight of a coefficient change (in units of the bulk axial factor) against a residual (E h dx)
PENALTY = 1e-3


def enabled() -> bool:
    return os.environ.get("PD_IMPLICIT_RIM_FIT", "") not in ("", "0")


def bulk_axial(grid) -> float:
    """The bulk G_S factor along an axis (the c^4 coefficient of a complete family)."""
    from .correction import bulk_moment_coefficients
    return float(bulk_moment_coefficients(grid)[3])


def _phi(c, s):
    c, s = np.asarray(c, float), np.asarray(s, float)
    return np.stack([c**4, c**3 * s, c**2 * s**2, c * s**3, s**4], axis=-1)


def kirsch_modes(x, y, R, E, nu):
    """(3, n, 2): Kirsch's displacements (infinite plate, plane stress, hole radius R at the origin) for a unit
    far-field tension along x, along y and along the diagonal."""
    G, kap = E / (2 * (1 + nu)), (3 - nu) / (1 + nu)
    r, th = np.hypot(x, y), np.arctan2(y, x)
    out = []
    for alpha in (0.0, math.pi / 2, math.pi / 4):
        t2 = th - alpha
        ur = 1 / (8 * G * r) * ((kap - 1) * r**2 + 2 * R**2 + 2 * np.cos(2 * t2) * (r**2 + R**2 * (kap + 1) - R**4 / r**2))
        ut = -1 / (4 * G * r) * np.sin(2 * t2) * (r**2 + R**2 * (kap - 1) + R**4 / r**2)
        out.append(np.column_stack([ur * np.cos(th) - ut * np.sin(th), ur * np.sin(th) + ut * np.cos(th)]))
    return np.array(out)


def _local_scene(R, off, dx, m, h, nu, margin):
    """A free square plate of an even number of cells around a circle of radius R centred ``off`` from the plate's
    centre (the lattice of the solved grid)."""
    from ..scene import load_scene_text
    n = 2 * int(math.ceil((R + margin) / dx + 1))
    w = n * dx
    return load_scene_text(f"""
[plate]
width = {w!r}
length = {w!r}
thickness = {float(h)!r}
[material]
E = 1.0
nu = {float(nu)!r}
[discretization]
spacing = {float(dx)!r}
horizon = {float(m)!r}
[[load]]
kind = "edge_traction"
edge = "top"
value = 1.0
[[load]]
kind = "edge_traction"
edge = "bottom"
value = 1.0
[[hole]]
shape = "circle"
center = [{float(off[0])!r}, {float(off[1])!r}]
radius = {float(R)!r}
""")


def _config() -> str:
    return "v2_" + "_".join(os.environ.get(f"PD_IMPLICIT_RIM_FIT_{k}", d) for k, d in
                    (("METHOD", "admm"), ("W2", "1"), ("LAMBDA", "1e-4"), ("FLOOR", "0.2"), ("ENERGY", "1")))


@functools.lru_cache(maxsize=16)
def fit(R: float, offx: float, offy: float, dx: float, m: float, h: float, nu: float):
    """:func:`_fit`, kept on disk between runs (as the free-edge profile)."""
    import hashlib
    import json
    key = hashlib.sha1(repr((R, offx, offy, dx, m, h, nu, _config())).encode()).hexdigest()[:16]
    root = os.environ.get("PD_IMPLICIT_CACHE_DIR") or os.environ.get("NUMBA_CACHE_DIR") or \
        os.path.join(os.path.expanduser("~"), ".cache", "pd_implicit")
    path = os.path.join(root, f"rim_fit_{key}.npz")
    try:
        d = np.load(path, allow_pickle=False)
        coef = d["coef"] if d["coef"].size else None
        return d["pos"], coef, json.loads(str(d["report"]))
    except (OSError, ValueError, KeyError):
        pass
    pos, coef, report = _fit(R, offx, offy, dx, m, h, nu)
    try:
        os.makedirs(root, exist_ok=True)
        tmp = f"{path}.{os.getpid()}.tmp.npz"
        np.savez(tmp, pos=pos, coef=np.zeros(0) if coef is None else coef, report=json.dumps(report))
        os.replace(tmp, path)
    except OSError:
        pass
    return pos, coef, report


def _fit(R: float, offx: float, offy: float, dx: float, m: float, h: float, nu: float):
    """The fitted G_S coefficients near a circle of radius R whose centre is (offx, offy) from a cell corner of
    the lattice: (positions relative to the centre (n, 2), coefficients (n, 5), report)."""
    from .constants import PDConstants
    from .correction import surface_factors
    from .grid import build_grid
    from .stiffness import assemble

    t0 = time.perf_counter()
    delta = m * dx
    scene = _local_scene(R, (offx, offy), dx, m, h, nu, margin=7 * delta + 3 * dx)
    g = build_grid(scene)
    n = g.n_real
    x = g.x[:n] - np.array([offx, offy])
    fac, _, _ = surface_factors(g)
    consts = PDConstants.of_scene(scene)
    b_ip = consts.block("in_plane")[1]
    dist = np.hypot(x[:, 0], x[:, 1]) - R
    unk = np.flatnonzero(dist < 3 * delta + dx)
    eq = np.flatnonzero(dist < 4 * delta + 2 * dx)          # every point a changed factor reaches
    col = -np.ones(n, dtype=np.int64)
    col[unk] = np.arange(unk.size)
    row = -np.ones(n, dtype=np.int64)
    row[eq] = np.arange(eq.size)
    modes = kirsch_modes(x[:, 0], x[:, 1], R, 1.0, nu)             # (3, n, 2)
    K = assemble(g, consts, fac, 0.0, "in_plane")
    r0 = np.array([(K @ md.ravel()).reshape(-1, 2)[eq] for md in modes])   # (3, neq, 2)
    # bonds of the changed points' energies: residual derivative wrt the coefficients
    k_of = np.repeat(np.arange(n), np.diff(g.fam_ptr[: n + 1]))
    jb, ob = g.fam_j[: g.fam_ptr[n]].astype(np.int64), g.fam_off[: g.fam_ptr[n]].astype(np.int64)
    sel = col[k_of] >= 0
    kb, jb, ob = k_of[sel], jb[sel], ob[sel]
    ec, es = g.off_c[ob], g.off_s[ob]
    xi, vol = g.off_xi[ob], g.off_vol[ob]
    ph = _phi(ec, es)                                               # (nb, 5)
    nb_ = kb.size
    rows_i, cols_i, vals = [], [], []
    neq = eq.size
    for q in range(3):
        du = modes[q][jb] - modes[q][kb]
        s = (ec * du[:, 0] + es * du[:, 1]) / xi
        w = 2.0 * g.area * b_ip * vol * s                           # force on j along e per unit G
        for who, sgn in ((jb, 1.0), (kb, -1.0)):
            ok = row[who] >= 0
            for comp, ecomp in ((0, ec), (1, es)):
                rr = (q * neq + row[who[ok]]) * 2 + comp
                for c in range(5):
                    rows_i.append(rr)
                    cols_i.append(col[kb[ok]] * 5 + c)
                    vals.append(sgn * w[ok] * ecomp[ok] * ph[ok, c])
    nres = 3 * neq * 2
    nv = 5 * unk.size
    A = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows_i), np.concatenate(cols_i))), shape=(nres, nv))
    b0 = r0.reshape(-1)
    # per equation point: the uniaxial far-field tensions along its tangent (weight 1), along its radius and the
    # diagonal between (weight w2) as combinations of the three modes (x, y, diagonal)
    w2 = float(os.environ.get("PD_IMPLICIT_RIM_FIT_W2", "1"))
    th = np.arctan2(x[eq, 1], x[eq, 0])
    blocks = []
    for a_off, wt in ((math.pi / 2, 1.0), (0.0, w2), (math.pi / 4, w2)):
        al = th + a_off
        cc, ss, sc = np.cos(al) ** 2, np.sin(al) ** 2, np.sin(al) * np.cos(al)
        blocks.append((wt * (cc - sc), wt * (ss - sc), wt * 2 * sc))
    ri, ci, vi = [], [], []
    p_idx = np.arange(neq)
    for qn, coefs in enumerate(blocks):
        for q in range(3):
            for comp in range(2):
                ri.append((qn * neq + p_idx) * 2 + comp)
                ci.append((q * neq + p_idx) * 2 + comp)
                vi.append(coefs[q])
    Tr = sp.csr_matrix((np.concatenate(vi), (np.concatenate(ri), np.concatenate(ci))), shape=(nres, nres))
    A = (Tr @ A).tocsr()
    b0 = Tr @ b0
    # energy of the local tangential uniaxial stress, per changed point
    tx, ty = -x[kb, 1], x[kb, 0]
    tn = np.hypot(tx, ty)
    tx, ty = tx / tn, ty / tn
    et = ec * tx + es * ty                                           # e.t
    en = -ec * ty + es * tx                                          # e.n
    str_ = et**2 - nu * en**2                                        # e.eps.e, eps = t t - nu n n
    ew = (str_**2 * xi * vol)[:, None] * ph
    E_en = sp.csr_matrix((ew.ravel(), (np.repeat(col[kb], 5), (col[kb][:, None] * 5 + np.arange(5)).ravel())),
                         shape=(unk.size, nv))
    # floor on every bond of a changed point
    base = fac[kb, 3:8]
    gb = np.einsum("ij,ij->i", ph, base)
    bulk = bulk_axial(g)
    lo = np.minimum(FLOOR * bulk, gb)
    Aub = sp.csr_matrix((-ph.ravel(), (np.repeat(np.arange(nb_), 5), (col[kb][:, None] * 5 + np.arange(5)).ravel())),
                        shape=(nb_, nv))
    bub = gb - lo
    scale = g.area * h / dx                                          # E h dx with E = 1 (area = dx^2)
    t1 = time.perf_counter()
    method = os.environ.get("PD_IMPLICIT_RIM_FIT_METHOD", "admm")
    if method == "lp":
        d, status, msg = _solve_lp(A, b0, E_en, Aub, bub, nv, bulk, scale)
    else:
        d, status, msg = _solve_admm(A, b0, E_en, Aub, bub, nv, bulk, scale)
    t2 = time.perf_counter()
    report = {"status": status, "message": msg, "points": int(unk.size), "equations": int(nres),
              "setup_s": t1 - t0, "solve_s": t2 - t1,
              "residual_before": float(np.abs(b0).max() / scale)}
    if d is None:
        return x[unk], None, report
    res = A @ d + b0
    newfac = fac[unk, 3:8] + d.reshape(-1, 5)
    gnew = np.einsum("ij,ij->i", ph, newfac[col[kb]])
    report.update({"residual_after": float(np.abs(res).max() / scale),
                   "residual_l1_before": float(np.abs(b0).sum() / scale), "residual_l1_after": float(np.abs(res).sum() / scale),
                   "energy_change_max": float(np.abs(E_en @ d).max() / max(np.abs(E_en @ fac[unk, 3:8].ravel()).max(), 1e-300)),
                   "min_bond_factor_over_bulk": float(gnew.min() / bulk),
                   "min_bond_factor_before": float(gb.min() / bulk),
                   "points_changed": int(np.any(np.abs(d.reshape(-1, 5)) > 1e-12 * bulk, axis=1).sum())})
    return x[unk], newfac, report


def apply(scene, grid, fac):
    """``fac`` with the fitted rim factors at every circular hole with no crack within ``4 delta + 2 dx`` of
    its rim (module docstring), and a report."""
    report = {"rim_fit": True, "rim_fit_holes": []}
    if fac.shape[1] != 11:
        return fac, report
    out = fac.copy()
    dx, m = grid.dx, grid.delta / grid.dx
    x = grid.x[: grid.n_real]
    W, L = scene.plate.width, scene.plate.length
    for hole in scene.holes:
        reg = hole.region
        if reg.shape != "circle" and not (reg.is_ellipse and reg.axes[0] == reg.axes[1]):
            continue
        R = reg.axes[0]
        cx, cy = reg.center
        if any(float(np.min(segment_distance(np.array([cx]), np.array([cy]), c.start, c.end))) < R + 4 * grid.delta + 2 * dx
               for c in scene.cracks):
            report["rim_fit_holes"].append({"status": "skipped: a crack near the rim"})
            continue
        reach = R + 7 * grid.delta + 3 * dx            # the small plate of the fit: nothing else may lie in it
        if (abs(cx) + reach > W / 2 or abs(cy) + reach > L / 2
                or any(o is not hole and float(o.region.distance_to_outline(np.array([cx]), np.array([cy]))[0]) < reach
                       for o in scene.holes)):
            report["rim_fit_holes"].append({"status": "skipped: another hole or a plate edge within the fit's plate"})
            continue
        # the hole's centre relative to the nearest cell corner of the lattice
        gx0 = -W / 2 + round((cx + W / 2) / dx) * dx
        gy0 = -L / 2 + round((cy + L / 2) / dx) * dx
        pos, coef, rep = fit(float(R), float(cx - gx0), float(cy - gy0), float(dx), float(m), float(grid.h),
                             float(scene.material.nu))
        rep = dict(rep)
        report["rim_fit_holes"].append(rep)
        if coef is None:
            continue
        rel = x - np.array([cx, cy])
        key = {(int(round(p[0] / dx * 2)), int(round(p[1] / dx * 2))): i for i, p in enumerate(pos)}
        hit = 0
        for k in np.flatnonzero(np.hypot(rel[:, 0], rel[:, 1]) < R + 3 * grid.delta + 2 * dx):
            i = key.get((int(round(rel[k, 0] / dx * 2)), int(round(rel[k, 1] / dx * 2))))
            if i is not None:
                out[k, 3:8] = coef[i]
                hit += 1
        rep["points_applied"] = hit
        LAST.append(rep)
    return out, report


def _solve_lp(A, b0, E_en, Aub, bub, nv, bulk, scale):
    """L1 residual + L1 penalty, the floor and the kept energy exact: a linear program (HiGHS)."""
    from scipy.optimize import linprog
    nres, nen, nb_ = A.shape[0], E_en.shape[0], Aub.shape[0]
    I = sp.identity(nres, format="csr")
    Aeq = sp.vstack([sp.hstack([A, -A, -I, I]), sp.hstack([E_en, -E_en, sp.csr_matrix((nen, 2 * nres))])]).tocsc()
    beq = np.concatenate([-b0, np.zeros(nen)])
    Aub2 = sp.hstack([Aub, -Aub, sp.csr_matrix((nb_, 2 * nres))]).tocsc()
    cost = np.concatenate([np.full(2 * nv, PENALTY / bulk), np.full(2 * nres, 1.0 / scale)])
    sol = linprog(cost, A_ub=Aub2, b_ub=bub, A_eq=Aeq, b_eq=beq, bounds=(0, None), method="highs",
                  options={"time_limit": float(os.environ.get("PD_IMPLICIT_RIM_FIT_TL", "600"))})
    if sol.status != 0:
        return None, int(sol.status), sol.message
    return sol.x[:nv] - sol.x[nv:2 * nv], 0, sol.message


def _solve_admm(A, b0, E_en, Aub, bub, nv, bulk, scale, iters=4000, rho=None, tol=1e-7):
    """The bounded least squares as a convex QP, min ||A d + b0||^2 / scale^2 + lam ||d||^2 / bulk^2 with the kept
    energy (E d = 0) and the floors (Aub d <= bub) as constraints, by ADMM in OSQP's form (one sparse LU, then
    back-substitutions): variables scaled by the bulk factor."""
    from scipy.sparse.linalg import splu
    lam = float(os.environ.get("PD_IMPLICIT_RIM_FIT_LAMBDA", "1e-4"))
    An = A * (bulk / scale)
    bn = b0 / scale
    P = (An.T @ An + lam * sp.identity(nv)).tocsc()
    q = An.T @ bn
    en_s = np.maximum(np.sqrt(np.asarray(E_en.multiply(E_en).sum(axis=1)).ravel()), 1e-300)
    if os.environ.get("PD_IMPLICIT_RIM_FIT_ENERGY", "1") == "0":
        E_en = E_en[:0]
        en_s = en_s[:0]
    C = sp.vstack([sp.diags(1.0 / en_s) @ (E_en * bulk), -Aub]).tocsr()     # rows: energy (=0), floors (>= -bub/bulk)
    l = np.concatenate([np.zeros(E_en.shape[0]), -bub / bulk])
    u = np.concatenate([np.zeros(E_en.shape[0]), np.full(Aub.shape[0], np.inf)])
    diagP = P.diagonal()
    if rho is None:
        rho = float(os.environ.get("PD_IMPLICIT_RIM_FIT_RHO", "0")) or max(float(np.median(diagP)), 1e-6)
    sigma = 1e-6 * rho
    rho_v = np.where(l == u, 1e3 * rho, rho)
    lu = splu((P + sigma * sp.identity(nv) + C.T @ sp.diags(rho_v) @ C).tocsc())
    x = np.zeros(nv)
    z = np.clip(C @ x, l, u)
    y = np.zeros(C.shape[0])
    for it in range(iters):
        xt = lu.solve(sigma * x - q + C.T @ (rho_v * z - y))
        zt = C @ xt
        z_new = np.clip(zt + y / rho_v, l, u)
        y += rho_v * (zt - z_new)
        dz = np.abs(z_new - z).max()
        x, z = xt, z_new
        if it % 25 == 0:
            prim = np.abs(C @ x - z).max()
            dual = np.abs(P @ x + q + C.T @ y).max()
            if prim < tol and dual < tol * max(1.0, np.abs(q).max()) and dz < tol:
                break
    prim = float(np.abs(C @ x - np.clip(C @ x, l, u)).max())
    return x * bulk, 0, f"admm: {it + 1} iterations, largest constraint violation {prim:.2e} (bulk units), lambda {lam:g}"
