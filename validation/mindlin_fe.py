"""Independent Reissner-Mindlin plate FE (MITC4 on a graded tensor-product rectangle mesh) of the seed's 4.4
problem (phi = 0): quarter model 0 <= x <= W/2, 0 <= y <= L/2, centre crack |x| < a on y = 0.

Unknowns per node: w, phi_x, phi_y (Mindlin, gamma = grad w + phi, kappa = sym grad phi, the pd_implicit
post-processing convention). M = D[(1-nu) kappa + nu tr kappa I], Q = k_s G h gamma, k_s = 5/6.
Bending: 2x2 Gauss.  Transverse shear: MITC4 (Bathe-Dvorkin) assumed strain, which for rectangles is
gamma_x sampled at the midpoints of the edges eta = +-1 and interpolated linearly in eta, gamma_y sampled at
xi = +-1 and linear in xi.

Boundary conditions (quarter model):
  x = 0 (symmetry): phi_x = 0.
  y = 0 (symmetry), ligament x >= a: phi_y = 0; crack face x < a: free.
  y = L/2: edge moment M (work M phi_y); support = "ss" (hard simple support w = 0, phi_x = 0, as
      pd_implicit's mirrored layer) or "free" (the plate is then free-free, anticlastic; w = 0 at one node
      removes the only rigid mode the symmetry leaves).
  x = W/2: free.

Fracture: J by the equivalent domain integral over the half disc (doubled), and G by compliance
(release the tip node's phi_y = 0 constraint: crack advanced by one element, G = -dPi_total / dA with
Pi = -f.u/2). F1 = sqrt(E h^3 J / (12 pi)) / (M sqrt(a)).
"""
from __future__ import annotations

import argparse
import json
import time

import numpy as np
import scipy.sparse as sp

try:
    import pypardiso
    def spsolve(K, f):
        return pypardiso.spsolve(K.tocsr(), f)
except Exception:  # pragma: no cover
    from scipy.sparse.linalg import spsolve


def graded(x0, x1, xc, e_min, ratio, e_max, n_uniform=0):
    """1-D node coordinates on [x0, x1] containing xc, spacing e_min for n_uniform elements on each side of
    xc, then growing geometrically by `ratio` up to e_max."""
    def side(length):
        pts = [0.0]
        e = e_min
        k = 0
        while pts[-1] < length - 1e-12:
            if k >= n_uniform:
                e = min(e * ratio, e_max)
            pts.append(pts[-1] + e)
            k += 1
        pts = np.array(pts)
        # stretch the last bit so the end lands on `length`
        if len(pts) > 2 and pts[-1] - length > 0.5 * (pts[-1] - pts[-2]):
            pts = pts[:-1]
        pts[-1] = length
        return pts
    right = xc + side(x1 - xc) if x1 > xc else np.array([xc])
    left = xc - side(xc - x0)[::-1] if xc > x0 else np.array([xc])
    return np.unique(np.concatenate([left, right]))


class Plate:
    def __init__(self, xs, ys, E, nu, h, ks=5.0 / 6.0):
        self.xs, self.ys = np.asarray(xs), np.asarray(ys)
        self.E, self.nu, self.h, self.ks = E, nu, h, ks
        self.nx, self.ny = len(xs), len(ys)
        self.nn = self.nx * self.ny
        self.D = E * h**3 / (12 * (1 - nu**2))
        self.S = ks * E / (2 * (1 + nu)) * h
        X, Y = np.meshgrid(self.xs, self.ys, indexing="ij")
        self.X, self.Y = X.ravel(), Y.ravel()
        i, j = np.meshgrid(np.arange(self.nx - 1), np.arange(self.ny - 1), indexing="ij")
        i, j = i.ravel(), j.ravel()
        nid = lambda ii, jj: ii * self.ny + jj
        # node order: (-1,-1), (1,-1), (1,1), (-1,1)
        self.conn = np.stack([nid(i, j), nid(i + 1, j), nid(i + 1, j + 1), nid(i, j + 1)], axis=1)
        self.ax = 0.5 * (self.xs[i + 1] - self.xs[i])   # half sizes
        self.by = 0.5 * (self.ys[j + 1] - self.ys[j])
        self.xc = 0.5 * (self.xs[i + 1] + self.xs[i])
        self.yc = 0.5 * (self.ys[j + 1] + self.ys[j])
        self.ne = len(i)

    # ---------------------------------------------------------------- element operators
    XI = np.array([-1, 1, 1, -1.0]); ETA = np.array([-1, -1, 1, 1.0])
    GP = np.array([-1, 1]) / np.sqrt(3.0)

    def B_at(self, xi, eta):
        """Per element: Bb (ne, 3, 12) curvature [k_xx, k_yy, 2k_xy], Bs (ne, 2, 12) assumed shear,
        Bg (ne, 4, 12) [w_x, w_y? no: phi_x,x phi_y,x w_x ...] see below, N (4,)."""
        XI, ETA = self.XI, self.ETA
        N = 0.25 * (1 + XI * xi) * (1 + ETA * eta)
        dNxi = 0.25 * XI * (1 + ETA * eta)
        dNeta = 0.25 * ETA * (1 + XI * xi)
        ne = self.ne
        dNx = dNxi[None, :] / self.ax[:, None]          # (ne, 4)
        dNy = dNeta[None, :] / self.by[:, None]
        Bb = np.zeros((ne, 3, 12))
        Bb[:, 0, 1::3] = dNx                 # phi_x,x
        Bb[:, 1, 2::3] = dNy                 # phi_y,y
        Bb[:, 2, 1::3] = dNy                 # phi_x,y
        Bb[:, 2, 2::3] += dNx                # phi_y,x
        # MITC4 shear for rectangles
        Bs = np.zeros((ne, 2, 12))
        for etap, wgt in ((1.0, 0.5 * (1 + eta)), (-1.0, 0.5 * (1 - eta))):
            Nm = 0.25 * (1 + ETA * etap) * (1 + XI * 0.0)          # shape at (0, etap)
            dNm = 0.25 * XI * (1 + ETA * etap)
            Bs[:, 0, 0::3] += wgt * dNm[None, :] / self.ax[:, None]
            Bs[:, 0, 1::3] += wgt * Nm[None, :]
        for xip, wgt in ((1.0, 0.5 * (1 + xi)), (-1.0, 0.5 * (1 - xi))):
            Nm = 0.25 * (1 + XI * xip) * (1 + ETA * 0.0)
            dNm = 0.25 * ETA * (1 + XI * xip)
            Bs[:, 1, 0::3] += wgt * dNm[None, :] / self.by[:, None]
            Bs[:, 1, 2::3] += wgt * Nm[None, :]
        return N, dNx, dNy, Bb, Bs

    def stiffness(self):
        nu = self.nu
        Db = self.D * np.array([[1, nu, 0], [nu, 1, 0], [0, 0, (1 - nu) / 2]])
        Ke = np.zeros((self.ne, 12, 12))
        detJ = self.ax * self.by
        for xi in self.GP:
            for eta in self.GP:
                _, _, _, Bb, Bs = self.B_at(xi, eta)
                Ke += detJ[:, None, None] * (np.einsum("eki,kl,elj->eij", Bb, Db, Bb)
                                             + self.S * np.einsum("eki,ekj->eij", Bs, Bs))
        dofs = (3 * self.conn[:, :, None] + np.arange(3)[None, None, :]).reshape(self.ne, 12)
        r = np.repeat(dofs, 12, axis=1).ravel()
        c = np.tile(dofs, (1, 12)).ravel()
        return sp.csr_matrix((Ke.ravel(), (r, c)), shape=(3 * self.nn, 3 * self.nn))

    def edge_moment(self, M):
        """Consistent load of an edge moment M (work M phi_y) on y = ys[-1]."""
        f = np.zeros(3 * self.nn)
        j = self.ny - 1
        xs = self.xs
        wts = np.zeros(self.nx)
        d = np.diff(xs)
        wts[:-1] += 0.5 * d
        wts[1:] += 0.5 * d
        nodes = np.arange(self.nx) * self.ny + j
        f[3 * nodes + 2] = M * wts
        return f

    # ---------------------------------------------------------------- post-processing
    def fields_at_gauss(self, u):
        """Yield per Gauss point: N, dNx, dNy, M (ne,2,2), Q (ne,2), dphi (ne,2,2) [a,b]=phi_a,b,
        dw (ne,2), W (ne,), weight (ne,)."""
        ue = u.reshape(-1, 3)[self.conn]                  # (ne, 4, 3)
        nu = self.nu
        for xi in self.GP:
            for eta in self.GP:
                N, dNx, dNy, Bb, Bs = self.B_at(xi, eta)
                uflat = ue.reshape(self.ne, 12)
                gam = np.einsum("eki,ei->ek", Bs, uflat)
                dphi = np.empty((self.ne, 2, 2))
                dphi[:, 0, 0] = np.einsum("ei,ei->e", dNx, ue[:, :, 1])
                dphi[:, 0, 1] = np.einsum("ei,ei->e", dNy, ue[:, :, 1])
                dphi[:, 1, 0] = np.einsum("ei,ei->e", dNx, ue[:, :, 2])
                dphi[:, 1, 1] = np.einsum("ei,ei->e", dNy, ue[:, :, 2])
                dw = np.stack([np.einsum("ei,ei->e", dNx, ue[:, :, 0]),
                               np.einsum("ei,ei->e", dNy, ue[:, :, 0])], axis=1)
                kap = 0.5 * (dphi + np.swapaxes(dphi, 1, 2))
                tr = kap[:, 0, 0] + kap[:, 1, 1]
                M = self.D * ((1 - nu) * kap + nu * tr[:, None, None] * np.eye(2))
                Q = self.S * gam
                W = 0.5 * (np.einsum("eab,eab->e", M, kap) + np.einsum("eb,eb->e", Q, gam))
                yield N, dNx, dNy, M, Q, dphi, dw, W, self.ax * self.by

    def pressure(self, p):
        """Consistent load of a uniform pressure p (work p w)."""
        wx = np.zeros(self.nx); d = np.diff(self.xs); wx[:-1] += 0.5 * d; wx[1:] += 0.5 * d
        wy = np.zeros(self.ny); d = np.diff(self.ys); wy[:-1] += 0.5 * d; wy[1:] += 0.5 * d
        f = np.zeros(3 * self.nn)
        f[0::3] = p * np.outer(wx, wy).ravel()
        return f

    def J_domain(self, u, tip, r_in, r_out, p=0.0):
        """EDI J for a tip at (tip, 0) growing along +x, over the upper half disc; returns the
        full-disc value (2x, mode-I symmetry)."""
        r = np.hypot(self.X - tip, self.Y)
        s = np.clip((r - r_in) / (r_out - r_in), 0, 1)
        qn = 1 - s   # linear q, interpolated bilinearly
        qe = qn[self.conn]
        J = 0.0
        for N, dNx, dNy, M, Q, dphi, dw, W, wt in self.fields_at_gauss(u):
            qx = np.einsum("ei,ei->e", dNx, qe)
            qy = np.einsum("ei,ei->e", dNy, qe)
            qg = np.stack([qx, qy], axis=1)
            P = np.einsum("eab,ea->eb", M, dphi[:, :, 0]) + Q * dw[:, 0:1]   # M_ab phi_a,1 + Q_b w,1
            P[:, 0] -= W
            J += np.sum(np.einsum("eb,eb->e", P, qg) * wt)
            if p:
                qv = np.einsum("i,ei->e", N, qe)
                J -= np.sum(p * dw[:, 0] * qv * wt)     # pressure domain term (docs/fracture.md 2.1)
        return 2.0 * J

    def resultants_at(self, u, x, y):
        """M, Q at the element centre nearest (x, y) (centre values of the bilinear fields)."""
        e = int(np.argmin((self.xc - x) ** 2 + (self.yc - y) ** 2))
        vals = []
        for N, dNx, dNy, M, Q, dphi, dw, W, wt in self.fields_at_gauss(u):
            vals.append((M[e], Q[e]))
        Mm = np.mean([v[0] for v in vals], axis=0)
        Qm = np.mean([v[1] for v in vals], axis=0)
        return Mm, Qm


def solve_case(*, nu, h=0.5, a=0.5, W=10.0, L=10.0, E=200e3, M=1.0, support="ss", e_min=0.004,
               ratio=1.12, e_max=0.25, n_uniform=6, crack=True, domains=((0.05, 0.1), (0.05, 0.2),
               (0.1, 0.3), (0.1, 0.4)), compliance=True, quiet=False, pressure=0.0):
    t0 = time.time()
    xs = graded(0.0, W / 2, a, e_min, ratio, e_max, n_uniform)
    ys = graded(0.0, L / 2, 0.0, e_min, ratio, e_max, n_uniform)
    pl = Plate(xs, ys, E, nu, h)
    K = pl.stiffness()
    f = pl.edge_moment(M) if M else np.zeros(3 * pl.nn)
    if pressure:
        f = f + pl.pressure(pressure)
    nn = pl.nn
    X, Y = pl.X, pl.Y
    tol = 1e-9
    fixed = set()
    node = np.arange(nn)
    fixed.update((3 * node[np.abs(X) < tol] + 1).tolist())                     # phi_x = 0 on x = 0
    itip = int(np.argmin(np.abs(xs - a)))
    assert abs(xs[itip] - a) < 1e-9
    on_y0 = np.abs(Y) < tol
    lig = on_y0 & (X >= a - tol) if crack else on_y0
    fixed.update((3 * node[lig] + 2).tolist())                                  # phi_y = 0 on the ligament
    top = np.abs(Y - L / 2) < tol
    if support == "ss":
        fixed.update((3 * node[top] + 0).tolist())
        fixed.update((3 * node[top] + 1).tolist())
    elif support == "soft":          # soft simple support: w = 0 only
        fixed.update((3 * node[top] + 0).tolist())
    elif support == "free":
        corner = int(np.argmin((X - W / 2) ** 2 + (Y - L / 2) ** 2))
        fixed.add(3 * corner)
    else:
        raise ValueError(support)

    def solve_with(fixed_set):
        fx = np.array(sorted(fixed_set))
        free = np.setdiff1d(np.arange(3 * nn), fx)
        Kf = K[free][:, free].tocsr()
        uf = spsolve(Kf, f[free])
        u = np.zeros(3 * nn)
        u[free] = uf
        return u

    u = solve_with(fixed)
    out = dict(nu=nu, h=h, a=a, W=W, L=L, support=support, e_min=e_min, ratio=ratio, e_max=e_max,
               n_uniform=n_uniform, nodes=nn, dofs=3 * nn - len(fixed))
    Mc, _ = pl.resultants_at(u, 0.0, L / 4 if crack else 0.0)
    out["Myy_far"] = float(Mc[1, 1])
    if not crack:
        Mc0, _ = pl.resultants_at(u, 0.0, 0.0)
        out["Myy_centre"] = float(Mc0[1, 1]); out["Mxx_centre"] = float(Mc0[0, 0])
        out["time"] = time.time() - t0
        return out
    scale = M if M else pressure * (W / 2) ** 2
    F = lambda J: float(np.sign(J) * np.sqrt(E * h**3 * abs(J) / (12 * np.pi)) / (scale * np.sqrt(a)))
    out["J"] = {}
    out["F1_J"] = {}
    for ri, ro in domains:
        J = pl.J_domain(u, a, ri, ro, p=pressure)
        out["J"][f"{ri}-{ro}"] = J
        out["F1_J"][f"{ri}-{ro}"] = F(J)
    if compliance:
        # release the tip node: the crack grows by one element (e_min) at both tips of the full plate
        Pi0 = -0.5 * f @ u
        fixed2 = set(fixed)
        fixed2.discard(3 * (itip * pl.ny + 0) + 2)
        u2 = solve_with(fixed2)
        Pi1 = -0.5 * f @ u2
        da = xs[itip + 1] - xs[itip]
        G = -(4 * (Pi1 - Pi0)) / (2 * da)      # quarter -> whole plate; two tips
        out["G_compliance"] = G
        out["F1_G"] = F(G)
        out["J_next"] = pl.J_domain(u2, xs[itip + 1], domains[-1][0], domains[-1][1], p=pressure)
        out["F1_J_mid"] = F(0.5 * (out["J"][f"{domains[-1][0]}-{domains[-1][1]}"] + out["J_next"]))
    out["time"] = time.time() - t0
    return out


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--nu", type=float, default=0.3)
    ap.add_argument("--h", type=float, default=0.5)
    ap.add_argument("--W", type=float, default=10.0)
    ap.add_argument("--L", type=float, default=None)
    ap.add_argument("--support", default="ss")
    ap.add_argument("--e_min", type=float, default=0.004)
    ap.add_argument("--ratio", type=float, default=1.12)
    ap.add_argument("--e_max", type=float, default=0.25)
    ap.add_argument("--n_uniform", type=int, default=6)
    ap.add_argument("--nocrack", action="store_true")
    ap.add_argument("--nocompliance", action="store_true")
    a = ap.parse_args()
    out = solve_case(nu=a.nu, h=a.h, W=a.W, L=a.L or a.W, support=a.support, e_min=a.e_min, ratio=a.ratio,
                     e_max=a.e_max, n_uniform=a.n_uniform, crack=not a.nocrack, compliance=not a.nocompliance)
    print(json.dumps(out))
