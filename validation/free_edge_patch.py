"""The patch test at a free edge (issue 28, docs/boundaries.md section 3): a strip pulled along y, free at
x = +-W/2, whose exact solution is the uniform stress sigma_yy = s, sigma_xx = 0.  Prints, on the row of points
next to the strip's middle, the residual K u_exact - f of the exact linear field and the stresses of the discrete
solution (recovered with the second-order gradient, exact for the linear field itself), for

* ``today``: the model as it is (free edge: no layer, moments surface correction);
* ``taylor``: a layer of fictitious points outside the free edges whose displacements are the first-order Taylor
  expansion at the nearest plate point (tangential derivatives from Eq. 33, normal ones from the traction-free
  condition), folded into K as P^T K' P with the ghosts as energy-free DOFs (Scabbia, Zaccariotto & Galvanetto 2022);
* ``fitted``: the near-edge bond-energy factors G_S (five coefficients a point) changed by the least change that
  makes the traction-free uniform stress an exact discrete equilibrium and keeps that stress's energy at every
  point (a sparse least-squares problem).

Neither variant is in the package (docs/boundaries.md says why).  Dense solves: keep the strip small.

    python3 validation/free_edge_patch.py --spacings 0.05 0.025 --length 4
"""
from __future__ import annotations

import argparse
from dataclasses import replace

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from pd_implicit.core.constants import PDConstants
from pd_implicit.core.correction import surface_factors
from pd_implicit.core.energy import _assemble_chunk, _bself, _row_sizes_chunk
from pd_implicit.core.grid import build_grid
from pd_implicit.core.loads import load_vector
from pd_implicit.core.stiffness import _max_slots, assemble
from pd_implicit.gallery import free_edge_strip
from pd_implicit.post.gradient import shape_inverse
from pd_implicit.post.resultants import kinematics
from pd_implicit.scene import Support, load_scene_text

E, NU, H, S = 1000.0, 0.3, 0.1, 1.0


def strip(spacing: float, length: float):
    """The free strip 1 x ``length`` pulled by s on its short edges (:func:`pd_implicit.gallery.free_edge_strip`)."""
    return load_scene_text(free_edge_strip(spacing=spacing, length=length, thickness=H, E=E, nu=NU, value=S))


def exact(x):
    """u = eps x of sigma_yy = s (plane stress)."""
    return np.column_stack([-NU * S / E * x[:, 0], S / E * x[:, 1]])


def solve_free(K, f, x):
    """Dense solve of the free strip with its three rigid modes projected out."""
    n = x.shape[0]
    R = np.zeros((2 * n, 3))
    R[0::2, 0] = 1
    R[1::2, 1] = 1
    R[0::2, 2], R[1::2, 2] = -x[:, 1], x[:, 0]
    R, _ = np.linalg.qr(R)
    A = K.toarray() + abs(K).max() * R @ R.T
    return np.linalg.solve(A, f).reshape(-1, 2)


def stresses(grid, u):
    U = np.zeros((grid.n_real, 5))
    U[:, :2] = u
    N = kinematics(grid, U, E, NU, 5.0 / 6.0).N / H
    return N[:, 1, 1], N[:, 0, 0]


def k_with_ghost_dofs(grid, consts, fac, mu):
    """K' over every point of ``grid`` (ghosts as their own DOFs, energy of the plate points only)."""
    a, b, d, cs = consts.block("in_plane")
    n = grid.n_all
    is_real = np.zeros(n, dtype=np.bool_)
    is_real[:grid.n_real] = True
    rep = np.arange(n, dtype=np.int64)
    sgn = np.ones((n, 2))
    img_ptr, img = np.arange(n + 1, dtype=np.int64), np.arange(n, dtype=np.int64)
    fac = np.ascontiguousarray(fac)
    bself = _bself(False, 2, d, float(mu), n, is_real, grid.fam_ptr, grid.fam_j, grid.fam_off, grid.off_xi,
                   grid.off_c, grid.off_s, grid.off_vol, fac)
    maxs = 2 * _max_slots(grid)
    row_nnz = np.zeros(2 * n + 1, dtype=np.int64)
    _row_sizes_chunk(0, n, False, 2, n, rep, is_real, grid.fam_ptr, grid.fam_j, img_ptr, img, maxs, True, row_nnz)
    indptr = np.cumsum(row_nnz)
    indices, data = np.empty(indptr[-1], dtype=np.int32), np.empty(indptr[-1])
    _assemble_chunk(0, n, False, 2, b, d, cs, grid.area, 2.0 * grid.area * a, n, rep, sgn, is_real, grid.fam_ptr,
                    grid.fam_j, grid.fam_off, grid.off_xi, grid.off_c, grid.off_s, grid.off_vol, fac, float(mu),
                    img_ptr, img, maxs, True, bself, indptr, indices, data)
    return sp.csr_matrix((data, indices, indptr), shape=(2 * n, 2 * n))


def taylor_map(layered, free):
    """P (2 n_all x 2 n_real): the ghosts of ``layered``'s left/right layers Taylor-expanded at the nearest plate
    point, the normal derivatives from the traction-free condition of an edge x = const
    (u_,x = -nu v_,y, v_,x = -u_,y), the tangential ones from Eq. 33 on the ``free`` grid."""
    n = free.n_real
    Kinv, _ = shape_inverse(free)
    P = sp.lil_matrix((2 * layered.n_all, 2 * n))
    for k in range(n):
        P[2 * k, 2 * k] = P[2 * k + 1, 2 * k + 1] = 1.0
    real = layered.x[:n]
    for q in range(n, layered.n_all):
        k = int(np.argmin(np.hypot(real[:, 0] - layered.x[q, 0], real[:, 1] - layered.x[q, 1])))
        d = layered.x[q] - real[k]
        for t in range(free.fam_ptr[k], free.fam_ptr[k + 1]):       # d/dy of Eq. 33: sum_j c_j (f_j - f_k)
            j, o = free.fam_j[t], free.fam_off[t]
            c = (free.delta / free.off_xi[o]) ** 2 * free.off_vol[o] * ((free.x[j] - free.x[k]) @ Kinv[k])[1]
            for p_, w in ((j, c), (k, -c)):
                P[2 * q, 2 * p_ + 1] += -NU * d[0] * w      # d_x u_,x = d_x (-nu v_,y)
                P[2 * q, 2 * p_] += d[1] * w                # d_y u_,y
                P[2 * q + 1, 2 * p_] += -d[0] * w           # d_x v_,x = d_x (-u_,y)
                P[2 * q + 1, 2 * p_ + 1] += d[1] * w        # d_y v_,y
        P[2 * q, 2 * k] += 1.0
        P[2 * q + 1, 2 * k + 1] += 1.0
    return P.tocsr()


def fitted_factors(grid, consts, fac, x, length):
    """The moments scheme's G_S changed by the least change that zeroes the residual of the uniform sigma_yy on
    the rows within 2 delta + dx of the free edges and keeps that stress's bond energy at every changed point."""
    n, dx, delta = grid.n_real, grid.dx, grid.delta
    eps = np.array([[-NU, 0.0], [0.0, 1.0]]) * S / E
    free_d = 0.5 - np.abs(x[:, 0])
    load_d = length / 2 - np.abs(x[:, 1])
    eq = np.flatnonzero((free_d < 2 * delta + dx) & (load_d > 3 * delta))
    unk = np.flatnonzero((free_d < 3 * delta + dx) & (load_d > 2 * delta))
    col = -np.ones(n, dtype=int)
    col[unk] = np.arange(unk.size)
    b_ip, A = consts.block("in_plane")[1], grid.area
    K = assemble(grid, consts, fac, 0.0, "in_plane")
    r0 = (K @ exact(x).ravel()).reshape(-1, 2)
    rows, cols, vals = [], [], []

    def phi(c, s):
        return np.array([c**4, c**3 * s, c**2 * s**2, c * s**3, s**4])

    for qi, j in enumerate(eq):          # d (K u)_j / d g: the bond terms of j's and each neighbour's energy
        for t in range(grid.fam_ptr[j], grid.fam_ptr[j + 1]):
            k, o = grid.fam_j[t], grid.fam_off[t]
            e = np.array([grid.off_c[o], grid.off_s[o]])
            coef = -2.0 * A * b_ip * grid.off_vol[o] * (e @ eps @ e)
            for who in (j, k):
                if who < n and col[who] >= 0:
                    for cc, ph in enumerate(phi(*e)):
                        for a in range(2):
                            rows.append(2 * qi + a)
                            cols.append(5 * col[who] + cc)
                            vals.append(coef * ph * e[a])
    m = 2 * eq.size
    for ui, k in enumerate(unk):         # the bond energy of the stress at each changed point: unchanged
        for t in range(grid.fam_ptr[k], grid.fam_ptr[k + 1]):
            o = grid.fam_off[t]
            e = np.array([grid.off_c[o], grid.off_s[o]])
            w = (e @ eps @ e) ** 2 * grid.off_xi[o] * grid.off_vol[o] * A * b_ip * E
            for cc, ph in enumerate(phi(*e)):
                rows.append(m + ui)
                cols.append(5 * ui + cc)
                vals.append(w * ph)
    B = sp.csr_matrix((vals, (rows, cols)), shape=(m + unk.size, 5 * unk.size))
    rhs = np.concatenate([-r0[eq].ravel(), np.zeros(unk.size)])
    sol = spla.lsqr(B, rhs, atol=1e-15, btol=1e-15, iter_lim=100000)[0]
    out = fac.copy()
    out[unk, 3:8] += sol.reshape(-1, 5)
    lowest = min(phi(grid.off_c[grid.fam_off[t]], grid.off_s[grid.fam_off[t]]) @ out[k, 3:8]
                 for k in unk for t in range(grid.fam_ptr[k], grid.fam_ptr[k + 1]))
    return out, lowest, phi(1.0, 0.0) @ fac[0, 3:8]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spacings", type=float, nargs="+", default=[0.05, 0.025])
    ap.add_argument("--length", type=float, default=4.0, help="strip length (width 1): 4 keeps the loaded ends' "
                                                              "disturbance away from the middle row")
    ap.add_argument("--rows", type=int, default=5)
    args = ap.parse_args(argv)
    for dx in args.spacings:
        scene = strip(dx, args.length)
        grid = build_grid(scene)
        x = grid.x[:grid.n_real]
        consts = PDConstants.of_scene(scene)
        fac, mu, _ = surface_factors(grid)
        f = load_vector(scene, grid, "in_plane")
        K0 = assemble(grid, consts, fac, mu, "in_plane")
        layered = build_grid(replace(scene, supports=(Support("left", "simply_supported"),
                                                      Support("right", "simply_supported"))))
        facl, mul, _ = surface_factors(layered)
        P = taylor_map(layered, grid)
        Kt = (P.T @ k_with_ghost_dofs(layered, consts, facl, mul) @ P).tocsr()
        facf, lowest, bulk = fitted_factors(grid, consts, fac, x, args.length)
        Kf = assemble(grid, consts, facf, mu, "in_plane")
        mid = np.flatnonzero(np.abs(x[:, 1] - dx / 2) < 1e-9)
        mid = mid[np.argsort(x[mid, 0])][: args.rows]
        load = S * H * dx
        print(f"\nstrip 1 x {args.length:g}, dx = {dx:g}: residual K u_exact - f (x component / (s h dx)), first "
              f"{args.rows} points of the middle row; sigma_yy / s, sigma_xx / s of the solution")
        print("| x | residual today | taylor | fitted | sigma_yy today | taylor | fitted | sigma_xx today | taylor | fitted |")
        print("|---|---|---|---|---|---|---|---|---|---|")
        res = {nm: (Km @ exact(x).ravel() - f).reshape(-1, 2)[:, 0] / load for nm, Km in
               (("today", K0), ("taylor", Kt), ("fitted", Kf))}
        sol = {nm: stresses(grid, solve_free(Km, f, x)) for nm, Km in (("today", K0), ("taylor", Kt), ("fitted", Kf))}
        for k in mid:
            print(f"| {x[k, 0]:+.4f} | " + " | ".join(f"{res[nm][k]:+.4f}" for nm in res) + " | "
                  + " | ".join(f"{sol[nm][0][k]:.4f}" for nm in sol) + " | "
                  + " | ".join(f"{sol[nm][1][k]:+.4f}" for nm in sol) + " |")
        print(f"fitted: lowest bond factor G_S on the changed points {lowest:.3f} (bulk along a bond {bulk:.3f}); "
              f"K symmetric: taylor {abs(Kt - Kt.T).max() / abs(Kt).max():.1e}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
