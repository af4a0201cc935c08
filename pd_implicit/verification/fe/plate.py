"""Reissner-Mindlin plate references by NGSolve (the ``reference`` extra): the finite cracked plate, the twisting
crack, the bending hole.  Lazy imports: importing this module needs numpy only; NGSolve is imported by the solvers.

Conventions (pd_implicit's): unknowns w, phi_x, phi_y; gamma = grad w + phi, kappa = sym grad phi,
M = D [(1 - nu) kappa + nu tr(kappa) I], Q = k_s G h gamma.  Edge load of a boundary with outward normal n:
work int M_ab n_b phi_a ds (an edge moment M on y = const is M phi_y, a twist T on x = W/2 is T phi_y).

Element (NGSolve 6.2.2608): w in H1 of order k, phi in [H1]^2 of order k - 1, the shear strain in the energy
reduced by the interpolation into HCurl of order k - 1 (``Interpolate(grad w + phi, HCurl)``, the locking-free
MITC-type triangle of the NGSolve documentation), curved (order k) geometry, static condensation, sparse Cholesky.
Crack tips are refined geometrically (netgen's ``RefineHP``, vertex ``hpref``), free edges and hole rims get a
local mesh size of the edge-zone length h / sqrt(10).

Why NGSolve and not scikit-fem (measured 2026-12-24, 2 cores, load 2.7, one thread, CPU time; the simply
supported square, uniform load, centre deflection against Navier's series with the shear term,
:mod:`pd_implicit.verification.fe.library_choice`):

===========  =======================================  ================================================
h/L          NGSolve k = 3 / k = 4 (HCurl reduction)  scikit-fem P2 w + P2 phi (full / reduced shear)
===========  =======================================  ================================================
0.1          -3.8e-5 (2,098 DOFs, 0.03 s);            -1.4e-5 / -8.1e-6 (12,159 DOFs, 0.8 s)
             +1.6e-9 (4,113 DOFs, 0.08 s)
0.001        -9.8e-5 (2,098 DOFs, 0.04 s);            -4.4e-2 / -4.1e-3 (12,159 DOFs, 0.9 s): locks
             +4.9e-7 (4,113 DOFs, 0.07 s)
===========  =======================================  ================================================

scikit-fem has no locking-free Reissner-Mindlin element (one would have to write it, which is what the issue
wants to avoid); NGSolve's is in its documented toolbox, meshes curved holes and graded crack tips with netgen,
and is 10-100 x cheaper per digit here.
"""
from __future__ import annotations

import math
import time

import numpy as np

KS = 5.0 / 6.0


def stored(name: str) -> list[dict]:
    """Rows of a stored reference table (pd_implicit/verification/references/name), comment lines skipped."""
    import csv
    import os

    path = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "references", name)
    with open(path) as fh:
        return list(csv.DictReader(line for line in fh if not line.startswith("#")))


def by_level(fn, levels, **kw) -> list[tuple[dict, float]]:
    """``(fn(level=L, **kw), wall seconds)`` for each mesh level L: the drivers' mesh study."""
    out = []
    for lev in levels:
        t0 = time.perf_counter()
        out.append((fn(level=lev, **kw), time.perf_counter() - t0))
    return out


def _ng():
    import ngsolve

    ngsolve.SetNumThreads(1)
    return ngsolve


def versions() -> str:
    import ngsolve

    return f"NGSolve {ngsolve.__version__}"


# ------------------------------------------------------------------------------------------------ the solver
class Plate:
    """A solved Reissner-Mindlin plate: ``mesh``, the GridFunction and the field CoefficientFunctions
    (``w``, ``phi``, ``dphi`` [a, b] = phi_a,b, ``dw``, ``kappa``, ``M``, ``gamma`` (reduced), ``Q``, ``W``)."""

    def __init__(self, mesh, *, E, nu, h, ks=KS, order=3, fix_w="", fix_px="", fix_py="", pin="", edge=(),
                 pressure=0.0, background=None):
        ng = _ng()
        t0 = time.process_time()
        self.mesh, self.E, self.nu, self.h, self.ks, self.order = mesh, E, nu, h, ks, order
        self.D = E * h**3 / (12 * (1 - nu**2))
        self.S = ks * E / (2 * (1 + nu)) * h
        Vw = ng.H1(mesh, order=order, dirichlet=fix_w, dirichlet_bbnd=pin)
        Vx = ng.H1(mesh, order=order - 1, dirichlet=fix_px)
        Vy = ng.H1(mesh, order=order - 1, dirichlet=fix_py)
        fes = Vw * Vx * Vy
        (w, px, py), (v, qx, qy) = fes.TnT()
        G = ng.HCurl(mesh, order=order - 1)
        kap = lambda a, b: self._sym(ng.CF((ng.grad(a), ng.grad(b)), dims=(2, 2)))
        k1, k2 = kap(px, py), kap(qx, qy)
        g1 = ng.Interpolate(ng.grad(w) + ng.CF((px, py)), G)
        g2 = ng.Interpolate(ng.grad(v) + ng.CF((qx, qy)), G)
        a = ng.BilinearForm(fes, symmetric=True, condense=True)
        a += (ng.InnerProduct(self._moment(k1), k2) + self.S * g1 * g2) * ng.dx
        f = ng.LinearForm(fes)
        test = {"w": v, "phi_x": qx, "phi_y": qy}
        for bnd, comp, val in edge:                  # (boundary name, "w" | "phi_x" | "phi_y", load per length)
            f += val * test[comp] * ng.ds(bnd)
        if pressure:
            f += pressure * v * ng.dx
        a.Assemble()
        f.Assemble()
        u = ng.GridFunction(fes)
        inv = a.mat.Inverse(fes.FreeDofs(True), inverse="sparsecholesky")
        rhs = f.vec.CreateVector()
        rhs.data = f.vec + a.harmonic_extension_trans * f.vec
        u.vec.data = inv * rhs
        u.vec.data += a.harmonic_extension * u.vec
        u.vec.data += a.inner_solve * rhs
        self.gf, self.fes, self.ndof = u, fes, fes.ndof
        wg, pxg, pyg = u.components
        self.w, self.phi = wg, ng.CF((pxg, pyg))
        self.dphi = ng.CF((ng.grad(pxg), ng.grad(pyg)), dims=(2, 2))
        self.dw = ng.grad(wg)
        if background is not None:       # a known exact field (w, phi, dw, dphi CFs) the solution is added to
            bw, bphi, bdw, bdphi = background
            self.w, self.phi, self.dw, self.dphi = self.w + bw, self.phi + bphi, self.dw + bdw, self.dphi + bdphi
        self.kappa = self._sym(self.dphi)
        self.M = self._moment(self.kappa)
        Gh = ng.GridFunction(G)
        Gh.Set(self.dw + self.phi)                  # as the energy sees it (the interpolation, up to quadrature)
        self.gamma = Gh
        self.Q = self.S * Gh
        self.W = 0.5 * (ng.InnerProduct(self.M, self.kappa) + self.Q * self.gamma)
        self.cpu_s = time.process_time() - t0

    @staticmethod
    def _sym(g):
        return 0.5 * (g + g.trans)

    def _moment(self, k):
        ng = _ng()
        return self.D * ((1 - self.nu) * k + self.nu * ng.Trace(k) * ng.Id(2))

    def at(self, cf, x, y):
        """Point values of a CoefficientFunction at arrays x, y."""
        x, y = np.atleast_1d(x).astype(float), np.atleast_1d(y).astype(float)
        return np.array(cf(self.mesh(x, y)))

    def integrate(self, cf, region=None):
        """Integral over the model; the rule is of high order because the domain integrals' q has a kink in
        its second derivative inside elements (order 2k + 2 left 4e-4 of F1 between domains, 4k + 8 3e-5)."""
        ng = _ng()
        dom = self.mesh.Materials(region) if region else None
        return ng.Integrate(cf, self.mesh, order=4 * self.order + 8, definedon=dom)


# ------------------------------------------------------------------------------------------------ J and K
def _q(tip, r_in, r_out):
    """Smoothstep q (1 inside r_in, 0 outside r_out, C1) of the distance to (tip, 0): (q, grad q)."""
    ng = _ng()
    x1, x2 = ng.x - tip, ng.y
    r = ng.sqrt(x1 * x1 + x2 * x2)
    L = r_out - r_in
    s = ng.IfPos(r - r_in, ng.IfPos(r - r_out, 1.0, (r - r_in) / L), 0.0)
    q = 1 - 3 * s * s + 2 * s * s * s
    dqr = (-6 * s + 6 * s * s) / L
    return q, ng.CF((dqr * x1 / r, dqr * x2 / r))


def _region(pl):
    return "J" if "J" in pl.mesh.GetMaterials() else None


def J_domain(pl: Plate, tip, r_in, r_out, double=True):
    """J of the tip at (tip, 0) growing along +x by the equivalent domain integral (annulus r_in .. r_out);
    ``double``: the model is the half y >= 0 and the integrand is even in y."""
    ng = _ng()
    _, dq = _q(tip, r_in, r_out)
    P = ng.CF((pl.M[0, 0] * pl.dphi[0, 0] + pl.M[1, 0] * pl.dphi[1, 0] + pl.Q[0] * pl.dw[0] - pl.W,
               pl.M[0, 1] * pl.dphi[0, 0] + pl.M[1, 1] * pl.dphi[1, 0] + pl.Q[1] * pl.dw[0]))
    return (2.0 if double else 1.0) * pl.integrate(P * dq, _region(pl))


def _williams(x1, x2, mode, Ep, nu):
    """Plane-stress Williams field of unit K as CoefficientFunctions (sigma 2x2, du/dx1 (2), eps 2x2): the
    formulas of pd_implicit.post.auxiliary.williams, written again here so that this module needs no pd_implicit."""
    ng = _ng()
    r = ng.sqrt(x1 * x1 + x2 * x2)
    th = ng.atan2(x2, x1)
    mu, kap = Ep / (2 * (1 + nu)), (3 - nu) / (1 + nu)
    s, c, s3, c3 = ng.sin(th / 2), ng.cos(th / 2), ng.sin(1.5 * th), ng.cos(1.5 * th)
    a = 1 / ng.sqrt(2 * math.pi * r)
    if mode == 1:
        sig = (a * c * (1 - s * s3), a * c * (1 + s * s3), a * c * s * c3)
        F = (c * (kap - 1 + 2 * s * s), s * (kap + 1 - 2 * c * c))
        dF = (-0.5 * s * (kap - 1 + 2 * s * s) + 2 * s * c * c, 0.5 * c * (kap + 1 - 2 * c * c) + 2 * c * s * s)
    else:
        sig = (-a * s * (2 + c * c3), a * s * c * c3, a * c * (1 - s * s3))
        F = (s * (kap + 1 + 2 * c * c), -c * (kap - 1 - 2 * s * s))
        dF = (0.5 * c * (kap + 1 + 2 * c * c) - 2 * c * s * s, 0.5 * s * (kap - 1 - 2 * s * s) + 2 * s * c * c)
    S = ng.CF((sig[0], sig[2], sig[2], sig[1]), dims=(2, 2))
    A = 1 / (2 * mu * math.sqrt(2 * math.pi))
    du = ng.CF(tuple(A * (ng.cos(th) * Fi / 2 - ng.sin(th) * dFi) / ng.sqrt(r) for Fi, dFi in zip(F, dF)))
    eps = ((1 + nu) * S - nu * (sig[0] + sig[1]) * ng.Id(2)) / Ep
    return S, du, eps


def interaction(pl: Plate, tip, r_in, r_out, modes=(1, 2, 3), double=True):
    """K1, K2, K3 (K1 = lim sqrt(2r) M_22, K2 = lim sqrt(2r) M_12, K3 = lim sqrt(2r) Q_2) of the tip at (tip, 0)
    growing along +x by the interaction integrals of pd_implicit.post.fracture.interaction: the plane-stress
    analogue for modes 1, 2 (times sqrt(pi), E -> E h^3 / 12) with the equilibrium term Q_a phi^aux_a,1 q, the
    anti-plane analogue for mode 3 with -Q^aux_a phi_a,1 q."""
    ng = _ng()
    E, nu, h, ks = pl.E, pl.nu, pl.h, pl.ks
    q, dq = _q(tip, r_in, r_out)
    x1, x2 = ng.x - tip, ng.y
    M, Q, dphi1, dw1 = pl.M, pl.Q, ng.CF((pl.dphi[0, 0], pl.dphi[1, 0])), pl.dw[0]
    out = {}
    for m in modes:
        if m in (1, 2):
            Sa, du, ea = _williams(x1, x2, m, E * h**3 / 12, nu)
            k = math.sqrt(math.pi)
            Ma, dpa, ka = k * Sa, k * du, k * ea
            P = ng.CF(tuple(Ma[0, b] * dphi1[0] + Ma[1, b] * dphi1[1] + M[0, b] * dpa[0] + M[1, b] * dpa[1]
                            for b in (0, 1))) - ng.CF((ng.InnerProduct(M, ka), 0))
            I = pl.integrate(P * dq + Q * dpa * q, _region(pl))
            out[f"K{m}"] = E * h**3 / (24 * math.pi) * I
        else:
            mus = ks * E / (2 * (1 + nu)) * h
            r = ng.sqrt(x1 * x1 + x2 * x2)
            th = ng.atan2(x2, x1)
            a = 1 / ng.sqrt(2 * r)                    # sqrt(pi) / sqrt(2 pi r)
            Qa = ng.CF((-a * ng.sin(th / 2), a * ng.cos(th / 2)))
            dwa, ga = Qa[0] / mus, Qa / mus
            P = Qa * dw1 + Q * dwa - ng.CF((Q * ga, 0))
            I = pl.integrate(P * dq - Qa * dphi1 * q, _region(pl))
            out["K3"] = mus / math.pi * I
    return {k: (2.0 if double else 1.0) * v for k, v in out.items()}


class _Cx:
    """A complex CoefficientFunction as a pair (re, im): sums, products, conjugates; constants may be complex."""

    def __init__(self, re, im=0.0):
        self.re, self.im = re, im

    @staticmethod
    def of(v):
        return v if isinstance(v, _Cx) else _Cx(v.real, v.imag) if isinstance(v, complex) else _Cx(v)

    def __add__(self, o):
        o = _Cx.of(o)
        return _Cx(self.re + o.re, self.im + o.im)

    __radd__ = __add__

    def __sub__(self, o):
        return self + (-1.0) * _Cx.of(o)

    def __mul__(self, o):
        o = _Cx.of(o)
        return _Cx(self.re * o.re - self.im * o.im, self.re * o.im + self.im * o.re)

    __rmul__ = __mul__

    def conj(self):
        return _Cx(self.re, -1.0 * self.im)


def k3_completed(pl: Plate, tip, r_in, r_out, double=True):
    """K3 of the tip at (tip, 0) growing along +x with the completed mode-3 auxiliary field of
    pd_implicit.post.auxiliary.transverse_shear_completed (its closed form written again here, so that this module
    needs no pd_implicit) and the full Mindlin pair's integrand, ``[M^aux phi_,1 + M phi^aux_,1 - M kappa^aux
    d_1b + Q^aux w_,1 + Q w^aux_,1 - Q gamma^aux d_1b] q_,b + R_a phi_a,1 q``, on the nominal tip (the FE tip is
    exact).  In the continuum it equals :func:`interaction`'s K3 (docs/fracture.md, "K3: a completed auxiliary field")."""
    ng = _ng()
    E, nu, h, ks = pl.E, pl.nu, pl.h, pl.ks
    q, dq = _q(tip, r_in, r_out)
    x1, x2 = ng.x - tip, ng.y
    r, th = ng.sqrt(x1 * x1 + x2 * x2), ng.atan2(x2, x1)

    def zp(p):
        return _Cx(r**p * ng.cos(p * th), r**p * ng.sin(p * th))

    D, C = pl.D, pl.S
    kap = (3 - nu) / (1 + nu)
    A = math.sqrt(2) * (3 + 5 * nu) / 30
    c1, c2 = -math.sqrt(2) / 6 + kap * A / (1 - nu), math.sqrt(2) / 4 + 1.5 * A / (1 - nu)
    d0 = 2 / D * (c2 - 1.5 * c1)
    z12, zm12 = zp(0.5), zp(-0.5)
    z = z12 * z12
    Phi = (1j / D) * (c1 * zp(1.5) + c2 * (z * z12.conj()))
    dz = (1j / D) * (1.5 * c1 * z12 + c2 * z12.conj())
    dzb = (1j / D) * (0.5 * c2 * (z * zm12.conj()))
    Px, Py = dz + dzb, 1j * (dz - dzb)
    dpa = ((Px.re, Py.re), (Px.im, Py.im))              # phi^aux_a,b
    dw0 = (math.sqrt(2) / C / 4j) * zm12
    dw1 = (-(d0 / 6)) * (((1 / 4j) * zm12) * (r * r) + z.conj() * z12.im)
    gw = (2 * (dw0 + dw1).re, -2 * (dw0 + dw1).im)
    gam = (gw[0] + Phi.re, gw[1] + Phi.im)
    R = (-C * (2 * dw1.re + Phi.re), -C * (-2 * dw1.im + Phi.im))
    ka = [[dpa[0][0], 0.5 * (dpa[0][1] + dpa[1][0])], [0.5 * (dpa[0][1] + dpa[1][0]), dpa[1][1]]]
    tr = dpa[0][0] + dpa[1][1]
    Ma = [[D * ((1 - nu) * ka[a][b] + (nu * tr if a == b else 0.0)) for b in range(2)] for a in range(2)]
    M, Q, dw1_act = pl.M, pl.Q, pl.dw[0]
    dphi1 = (pl.dphi[0, 0], pl.dphi[1, 0])
    P = []
    for b in (0, 1):
        v = (Ma[0][b] * dphi1[0] + Ma[1][b] * dphi1[1] + M[0, b] * dpa[0][0] + M[1, b] * dpa[1][0]
             + C * gam[b] * dw1_act + Q[b] * gw[0])
        if b == 0:
            v = v - sum(M[a, c] * ka[a][c] for a in range(2) for c in range(2)) - (Q[0] * gam[0] + Q[1] * gam[1])
        P.append(v)
    integrand = P[0] * dq[0] + P[1] * dq[1] + (R[0] * dphi1[0] + R[1] * dphi1[1]) * q
    return (2.0 if double else 1.0) * C / math.pi * pl.integrate(integrand, _region(pl))


def plate_energy(K1, K2, K3, E, nu, h, ks=KS):
    """The seed's Eq. (41): J of the three factors."""
    return 12 * math.pi * (K1**2 + K2**2) / (E * h**3) + math.pi * K3**2 / (2 * ks * E / (2 * (1 + nu)) * h)


# ------------------------------------------------------------------------------------------------ cracked plates
def crack_quarter(*, W, L, a, h, maxh_far, tip_h, hp_levels, face_h=None, r_J=None, crack_h=None):
    """Mesh of the quarter 0 <= x <= W/2, 0 <= y <= L/2 with the crack face y = 0, x < a ("crack") and the
    ligament ("lig"); "right", "top", "sym" (x = 0), the vertex "corner" (W/2, L/2).  The tip is refined
    geometrically (hp_levels, factor 0.2); the half disc of radius r_J (default 0.85 a) about it is the region
    "J" that holds the domain integrals (the rest is "plate"), meshed with face_h as the ligament; the crack face
    with crack_h (its edge zone, width h / sqrt(10), carries the shear of the twisting problem)."""
    ng = _ng()
    from netgen.occ import Circle, Glue, OCCGeometry, WorkPlane

    wp = WorkPlane()
    wp.MoveTo(0, 0).LineTo(a, 0, "crack").LineTo(W / 2, 0, "lig").LineTo(W / 2, L / 2, "right")
    wp.LineTo(0, L / 2, "top").LineTo(0, 0, "sym")
    face = wp.Face()
    disc = Circle((a, 0), r_J or 0.85 * a).Face()
    inner, outer = face * disc, face - disc
    inner.faces.name, outer.faces.name = "J", "plate"
    if face_h:
        inner.faces.maxh = face_h
    shape = Glue([outer, inner])
    tip = shape.vertices.Nearest((a, 0, 0))
    tip.maxh, tip.hpref = tip_h, 1
    shape.vertices.Nearest((W / 2, L / 2, 0)).name = "corner"
    if face_h:
        for e in shape.edges:          # the ligament inside the disc only: the far ligament needs no refinement
            if e.name == "crack" or (e.name == "lig" and e.center.x < a + (r_J or 0.85 * a)):
                e.maxh = crack_h if (crack_h and e.name == "crack") else face_h
    mesh = ng.Mesh(OCCGeometry(shape, dim=2).GenerateMesh(maxh=maxh_far, grading=0.25))
    if hp_levels:
        mesh.RefineHP(hp_levels, factor=0.2)
    return mesh


MESHES = {  # (order, tip maxh / a, hp levels, crack-line maxh / max(h, a / 4)): the mesh study's levels
    1: (3, 0.05, 4, 0.5),
    2: (4, 0.025, 6, 0.25),
    3: (5, 0.0125, 8, 0.125),
    4: (6, 0.00625, 10, 0.0625),
}


def finite_plate_F1(*, nu, h, a=0.5, W=10.0, L=10.0, E=200e3, M=1.0, support="ss", level=2,
                    domains=((0.05, 0.2), (0.1, 0.3), (0.1, 0.4))):
    """The seed's 4.4 plate (phi = 0), quarter model: edge moment M on y = L/2 with hard simple support there
    (w = phi_x = 0; ``support="free"``: free-free, w = 0 at the corner), free sides, crack face free, symmetry
    phi_x = 0 on x = 0 and phi_y = 0 on the ligament.  F1 = sqrt(E h^3 J / (12 pi)) / (M sqrt(a)) per domain."""
    order, tip_h, hp, fh = MESHES[level]
    mesh = crack_quarter(W=W, L=L, a=a, h=h, maxh_far=min(W, L) / 8, tip_h=tip_h * a, hp_levels=hp,
                         face_h=fh * max(h, a / 4), crack_h=fh * min(h, a))
    pl = Plate(mesh, E=E, nu=nu, h=h, order=order, fix_w="top" if support == "ss" else "",
               fix_px="sym|top" if support == "ss" else "sym", fix_py="lig",
               pin="" if support == "ss" else "corner", edge=[("top", "phi_y", M)])
    F = {f"{ri}-{ro}": math.sqrt(E * h**3 * abs(J_domain(pl, a, ri, ro)) / (12 * math.pi)) / (M * math.sqrt(a))
         for ri, ro in domains}
    return dict(nu=nu, h_over_a=h / a, W=W, level=level, order=order, ndof=pl.ndof, cpu_s=pl.cpu_s, F1=F)


def twist_K(*, nu, h, a=0.5, W=40.0, E=200e3, T=1.0, level=2, domains=((0.05, 0.2), (0.1, 0.3), (0.1, 0.4))):
    """The free-free W x W plate under the remote twist M_xy = T, quarter model with the antisymmetry conditions
    (w = phi_x = 0 on the ligament, w = phi_y = 0 on x = 0).  F2 = K2 / (T sqrt(a)), F3 = K3 / (T sqrt(a)) per
    domain, and Eq. (41) of K2, K3 over the EDI's J."""
    pl = twist_plate(nu=nu, h=h, a=a, W=W, E=E, T=T, level=level)
    s = T * math.sqrt(a)
    out = dict(nu=nu, h_over_a=h / a, W=W, level=level, order=MESHES[level][0], ndof=pl.ndof, cpu_s=pl.cpu_s)
    for ri, ro in domains:
        k = interaction(pl, a, ri, ro, modes=(2, 3))
        J = J_domain(pl, a, ri, ro)
        out[f"{ri}-{ro}"] = dict(F2=k["K2"] / s, F3=k["K3"] / s,
                                 eq41_over_J=plate_energy(0.0, k["K2"], k["K3"], E, nu, h) / J)
    return out


def twist_plate(*, nu, h, a=0.5, W=40.0, E=200e3, T=1.0, level=2) -> Plate:
    """The solved quarter plate of :func:`twist_K` (x, y >= 0; the field is odd in y: :func:`twist_sample`)."""
    order, tip_h, hp, fh = MESHES[level]
    mesh = crack_quarter(W=W, L=W, a=a, h=h, maxh_far=W / 8, tip_h=tip_h * a, hp_levels=hp,
                         face_h=fh * max(h, a / 4), crack_h=fh * min(h, a))
    # solved as the uniform twist (exact: w = -c x y, phi = c (y, x), c = T / (D (1 - nu)), Q = 0) plus the
    # crack's perturbation, whose only load is the crack face's traction (+T on phi_x): the whole field grows as
    # W^2 and solving for it directly lost 0.5 % of F3 at W = 80, h/a = 0.1 to round-off
    ng = _ng()
    c = T / (E * h**3 / (12 * (1 - nu**2)) * (1 - nu))
    bg = (-c * ng.x * ng.y, ng.CF((c * ng.y, c * ng.x)), ng.CF((-c * ng.y, -c * ng.x)),
          ng.CF((0, c, c, 0), dims=(2, 2)))
    return Plate(mesh, E=E, nu=nu, h=h, order=order, fix_w="lig|sym", fix_px="lig", fix_py="sym",
                 edge=[("crack", "phi_x", T)], background=bg)


def twist_sample(pl: Plate, points) -> dict:
    """The twist plate's field at ``points`` (n, 2) with x >= 0: ``dw`` (n, 2), ``phi`` (n, 2), ``dphi`` (n, 2, 2)
    [a, b] = phi_a,b, ``M`` (n, 2, 2), ``Q`` (n, 2).  Points below y = 0 take the quarter's values at (x, -y) with the
    signs of a field odd in y (w, phi_x odd, phi_y even); a point on y = 0 takes the upper crack face's (or the
    ligament's) values: give a point of the lower face a tiny negative y."""
    p = np.asarray(points, dtype=float)
    x, y = p[:, 0], np.abs(p[:, 1])
    odd = np.where(p[:, 1] < 0, -1.0, 1.0)
    dw = pl.at(pl.dw, x, y).reshape(-1, 2)
    phi = pl.at(pl.phi, x, y).reshape(-1, 2)
    dphi = pl.at(pl.dphi, x, y).reshape(-1, 2, 2)
    M = pl.at(pl.M, x, y).reshape(-1, 2, 2)
    Q = pl.at(pl.Q, x, y).reshape(-1, 2)
    # under y -> -y a field odd in y: d/dx of odd is odd, d/dy of odd is even (and the other way for even ones)
    sv = np.column_stack([odd, np.ones_like(odd)])      # (w_,x, w_,y), (phi_x, phi_y), (Q_x, Q_y): odd, even
    st = np.ones((len(x), 2, 2))
    st[:, 0, 0], st[:, 1, 1] = odd, odd                 # phi_x,x odd, phi_y,y odd; phi_x,y, phi_y,x even
    return {"dw": dw * sv, "phi": phi * sv, "dphi": dphi * st, "M": M * st, "Q": Q * sv}


# ------------------------------------------------------------------------------------------------ bending hole
def bending_hole(*, R_over_h, W_over_R=20.0, R=1.0, E=1000.0, nu=0.3, M=1.0, level=2, profile_x=None):
    """Square plate |x|, |y| <= W/2 with a free circular hole of radius R, edge moment M on y = +-W/2, free sides.
    Quarter model: phi_x = 0 on x = 0, phi_y = 0 on y = 0, w = 0 at (W/2, 0).  SCF = M_tt(R, 0) / M = M_yy(R, 0)
    / M, M_tt_90 = M_xx(0, R) / M (the rim is free: M_rr = 0 there), and M_yy(x, 0) / M at ``profile_x`` (in R)."""
    ng = _ng()
    from netgen.occ import Circle, OCCGeometry, Rectangle

    h = R / R_over_h
    W = W_over_R * R
    order, nrim, grow = {1: (3, 64, 0.3), 2: (4, 128, 0.25), 3: (5, 256, 0.2)}[level]
    face = Rectangle(W / 2, W / 2).Face() - Circle((0, 0), R).Face()
    for e in face.edges:
        c = e.center
        if abs(math.hypot(c.x, c.y) - R) < 0.5 * R and c.x > 1e-9 and c.y > 1e-9:
            e.name, e.maxh = "rim", min(math.pi * R / (2 * nrim), h / math.sqrt(10) / 2 ** (level - 1))
        elif abs(c.y - W / 2) < 1e-9:
            e.name = "top"
        elif abs(c.x) < 1e-9:
            e.name = "sym_x"
        elif abs(c.y) < 1e-9:
            e.name = "sym_y"
    pin = face.vertices.Nearest((W / 2, 0, 0))
    pin.name = "pin"
    from netgen.meshing import MeshingParameters

    mp = MeshingParameters(maxh=W / 16, grading=grow)
    for x in np.linspace(R, 3.2 * R, 45):            # the profile's ligament, R .. 3 R: size R / (4 2^level)
        mp.RestrictH(x=x, y=0.0, z=0.0, h=R / (4 * 2**level))
    mesh = ng.Mesh(OCCGeometry(face, dim=2).GenerateMesh(mp=mp))
    mesh.Curve(order)
    pl = Plate(mesh, E=E, nu=nu, h=h, order=order, fix_px="sym_x", fix_py="sym_y", pin="pin",
               edge=[("top", "phi_y", M)])
    eps = 1e-9 * R
    Myy = lambda xs: pl.at(pl.M[1, 1], np.asarray(xs) * R, np.full(len(xs), eps)).ravel() / M
    out = dict(R_over_h=R_over_h, W_over_R=W_over_R, level=level, order=order, ndof=pl.ndof, cpu_s=pl.cpu_s,
               SCF=float(Myy([1.0 + 1e-9])[0]),
               M_tt_90=float(pl.at(pl.M[0, 0], [eps], [R * (1 + 1e-9)]).ravel()[0] / M))
    if profile_x is not None:
        out["profile"] = Myy(profile_x)
    return out


def hole_infinite_plate(Roh, nu=0.3, ks=KS, R=1.0, E=1000.0, M=1.0, r_eval=None):
    """Closed form (not FE) of the INFINITE Reissner-Mindlin plate with a free circular hole, far field M_yy = M:
    phi = grad a + rot b, a biharmonic (far field + A1 ln r + (A2 + A3 r^-2) cos 2t), b = B K_2(lambda r) sin 2t,
    lambda^2 = 10 / h^2; the free-edge conditions M_rr = M_rt = Q_r = 0 fix A1..A3, B (moved here from
    validation/bending_hole_fe.py of c41cdcf).  Returns SCF = M_tt(R, 0)/M, M_tt(R, 90)/M and (r_eval) M_yy(r, 0)/M."""
    from scipy.special import kve

    h = R / Roh
    D = E * h**3 / (12 * (1 - nu**2))
    C = ks * E / (2 * (1 + nu)) * h
    lam = np.sqrt(2 * C / (D * (1 - nu)))
    kxx = -nu * M / (D * (1 - nu**2))
    kyy = M / (D * (1 - nu**2))
    cf, cF = (kxx - kyy) / 4, (kxx + kyy) / 4          # a0 = cF r^2 + cf r^2 cos 2t

    def pw(c, n, r):  # derivatives 0..3 of c r^n
        return np.array([c * r**n, c * n * r**(n - 1), c * n * (n - 1) * r**(n - 2),
                         c * n * (n - 1) * (n - 2) * r**(n - 3)])

    def harm2(fd, gd, r):
        """cos2t / sin2t amplitudes of M_rr, M_tt, M_rt, Q_r for a = f cos2t, b = g sin2t."""
        f, f1, f2, f3 = fd
        g, g1, g2 = gd
        P = f1 + 2 * g / r
        P1 = f2 + 2 * g1 / r - 2 * g / r**2
        S = -2 * f / r - g1
        S1 = -2 * f1 / r + 2 * f / r**2 - g2
        Mrr = D * (P1 + nu * (P + 2 * S) / r)
        Mtt = D * ((P + 2 * S) / r + nu * P1)
        Mrt = D * (1 - nu) / 2 * (-2 * P / r + S1 - S / r)
        lapf1 = f3 + f2 / r - f1 / r**2 - 4 * f1 / r**2 + 8 * f / r**3
        Qr = D * lapf1 + C * 2 * g / r
        return np.array([Mrr, Mtt, Mrt, Qr])

    z0 = np.zeros(3)

    def Kd(r):
        # K_2(lam r) scaled by exp(lam R) (kve avoids underflow for thin plates)
        z = lam * r
        sc = np.exp(-lam * (r - R))
        K = lambda n: kve(n, z) * sc
        return np.array([K(2), -lam * (K(1) + K(3)) / 2, lam**2 * (K(0) + 2 * K(2) + K(4)) / 4])

    def basis(r):
        cols = [harm2(pw(1.0, 0, r), z0, r), harm2(pw(1.0, -2, r), z0, r), harm2(np.zeros(4), Kd(r), r)]
        far = harm2(pw(cf, 2, r), z0, r)
        return np.array(cols).T, far   # (4 quantities, 3 unknowns)

    A, far = basis(R)
    rows = [0, 2, 3]                    # M_rr, M_rt, Q_r vanish at r = R
    coef = np.linalg.solve(A[rows], -far[rows])
    # axisymmetric part: F = cF r^2 + A1 ln r ; M_rr = D (F'' + nu F'/r) = 0 at R
    # F'' = 2cF - A1/r^2, F'/r = 2cF + A1/r^2
    A1 = 2 * cF * (1 + nu) * R**2 / (1 - nu)

    def Mtt_Mrr(r):
        Ab, fr = basis(r)
        harm = fr + Ab @ coef
        Frr = 2 * cF - A1 / r**2
        Fr_r = 2 * cF + A1 / r**2
        Mtt0 = D * (Fr_r + nu * Frr)
        Mrr0 = D * (Frr + nu * Fr_r)
        return Mtt0, harm[1], Mrr0, harm[0]

    m0, m2, _, _ = Mtt_Mrr(R)
    out = dict(R_over_h=Roh, lam_R=lam * R, SCF=(m0 + m2) / M, M_tt_90=(m0 - m2) / M)
    if r_eval is not None:
        vals = []
        for r in np.atleast_1d(r_eval):
            a0, a2, _, _ = Mtt_Mrr(r)
            vals.append((a0 + a2) / M)          # M_yy(x,0) = M_tt at theta = 0
        out["Myy_profile"] = np.array(vals)
    return out
