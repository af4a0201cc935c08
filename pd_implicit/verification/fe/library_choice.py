"""The measurement behind the choice of NGSolve for the plate references (docs/references.md): the simply
supported (hard: w = 0 and the tangential rotation 0) square Reissner-Mindlin plate under a uniform load, centre
deflection against Navier's series with the shear term (exact for this plate: w = w_Kirchhoff + M_Marcus / (k_s G h)),
thick and thin (h/L = 0.1, 0.001), error against DOFs and CPU time.

    /tmp/fevenv/bin/python -m fe.library_choice     (from pd_implicit/verification; needs ngsolve and scikit-fem)

NGSolve: w order k, phi order k - 1, shear reduced by the HCurl interpolation (:class:`.plate.Plate`).
scikit-fem 12 has no locking-free Reissner-Mindlin element; its plain P2 w + P2 phi triangle (full or reduced
shear quadrature) is what one gets without writing an element, and it locks as h/L -> 0.
"""
from __future__ import annotations

import math
import time

import numpy as np

E, NU, KS, P = 1.0, 0.3, 5.0 / 6.0, 1.0


def navier(h, terms=401):
    """Centre deflection of the hard simply supported unit square, uniform load P (Navier + shear term)."""
    D, S = E * h**3 / (12 * (1 - NU**2)), KS * E / (2 * (1 + NU)) * h
    w = 0.0
    for m in range(1, terms, 2):
        for n in range(1, terms, 2):
            a2 = (m * math.pi) ** 2 + (n * math.pi) ** 2
            w += 16 * P / (math.pi**2 * m * n) / (D * a2**2) * (1 + D * a2 / S) * (-1) ** ((m + n) // 2 - 1)
    return w


def ngsolve_square(h, maxh, order):
    import ngsolve as ng
    from netgen.geom2d import unit_square

    from .plate import Plate

    t0 = time.process_time()
    mesh = ng.Mesh(unit_square.GenerateMesh(maxh=maxh))
    pl = Plate(mesh, E=E, nu=NU, h=h, order=order, fix_w="left|right|top|bottom", fix_px="top|bottom",
               fix_py="left|right", pressure=P)
    return float(pl.at(pl.w, 0.5, 0.5).ravel()[0]), pl.ndof, time.process_time() - t0


def skfem_square(h, n, shear_intorder=None):
    import skfem as fem
    from skfem.helpers import grad

    t0 = time.process_time()
    m = fem.MeshTri.init_tensor(np.linspace(0, 1, n + 1), np.linspace(0, 1, n + 1))
    e = fem.ElementVector(fem.ElementTriP2(), 3)           # (w, phi_x, phi_y)
    D, S = E * h**3 / (12 * (1 - NU**2)), KS * E / (2 * (1 + NU)) * h

    @fem.BilinearForm
    def bend(u, v, _):
        du, dv = grad(u), grad(v)
        kx, ky, kxy = du[1][0], du[2][1], 0.5 * (du[1][1] + du[2][0])
        lx, ly, lxy = dv[1][0], dv[2][1], 0.5 * (dv[1][1] + dv[2][0])
        return D * ((kx + NU * ky) * lx + (ky + NU * kx) * ly + 2 * (1 - NU) * kxy * lxy)

    @fem.BilinearForm
    def shear(u, v, _):
        du, dv = grad(u), grad(v)
        return S * ((du[0][0] + u[1]) * (dv[0][0] + v[1]) + (du[0][1] + u[2]) * (dv[0][1] + v[2]))

    @fem.LinearForm
    def load(v, _):
        return P * v[0]

    b = fem.Basis(m, e)
    K = bend.assemble(b) + shear.assemble(fem.Basis(m, e, intorder=shear_intorder or 4))
    x, comp = b.doflocs, np.arange(b.N) % 3
    lr = np.isclose(x[0], 0) | np.isclose(x[0], 1)
    tb = np.isclose(x[1], 0) | np.isclose(x[1], 1)
    fixed = np.nonzero(((comp == 0) & (lr | tb)) | ((comp == 2) & lr) | ((comp == 1) & tb))[0]
    u = fem.solve(*fem.condense(K, load.assemble(b), D=fixed))
    c = np.nonzero((comp == 0) & np.isclose(x[0], 0.5) & np.isclose(x[1], 0.5))[0][0]
    return float(u[c]), b.N - len(fixed), time.process_time() - t0


def main():
    import ngsolve
    import skfem

    print(f"# NGSolve {ngsolve.__version__}, scikit-fem {skfem.__version__}; relative error of the centre deflection")
    for h in (0.1, 0.001):
        ref = navier(h)
        for order in (2, 3, 4):
            for maxh in (0.2, 0.1, 0.05):
                w, n, t = ngsolve_square(h, maxh, order)
                print(f"h/L {h}: NGSolve k={order} maxh={maxh}: {n} DOFs, error {w / ref - 1:+.1e}, {t:.2f} s CPU")
        for n in (8, 16, 32):
            for io in (None, 2):
                w, nd, t = skfem_square(h, n, io)
                print(f"h/L {h}: scikit-fem P2/P2 {n}x{n} shear quadrature {io or 'full'}: {nd} DOFs, "
                      f"error {w / ref - 1:+.1e}, {t:.2f} s CPU")


if __name__ == "__main__":
    main()
