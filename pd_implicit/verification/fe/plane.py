"""Plane-stress finite element references with NGSolve (netgen/OCC mesher): Bowie's radial crack(s) at a
circular hole in a finite square plate, and the two checks of that reference (the hole without a crack, the
centre crack without a hole).  Used by ``validation/bowie_fe.py``; the stored table is
``verification/references/bowie_fe.csv`` and docs/references.md says how it was checked.

Model (R the hole radius, L = W/2 the half side, H the half height, tension ``sigma`` on y = +-H, sides free):

* ``two``: two symmetric cracks along the x axis, tips at x = +-(R + s); quarter model x, y >= 0 (u = 0 on
  x = 0, v = 0 on the ligament y = 0, x >= R + s; the crack face R < x < R + s is free).
* ``one``: one crack along +x, tip at x = R + s; half model y >= 0 (v = 0 on y = 0 outside the hole and the
  crack, u = 0 at the corner (-L, 0) against the rigid x-translation).
* ``center``: a centre crack of half length a = s, no hole (quarter model).
* ``nocrack``: the hole alone (quarter model); :func:`solve` returns the hoop stress at (R, 0).

Discretisation: the OCC face with the exact circular rim, netgen triangles with a local size ``h * h_tip * rho``
at the tip (rho = the tip's clearance to the rim, the crack mouth and the plate's edges), ``hp_levels``
geometric refinement levels towards the tip (netgen's ``RefineHP``, factor 0.125), curved elements and
``VectorH1`` of polynomial order ``order``; sparse Cholesky.  K_I = sqrt(E J) (plane stress) with J from the
equivalent domain integral (:func:`j_domain`) on the FE fields, J = 2 x the half model's integral.

Only numpy and NGSolve are imported, inside the functions: ``import pd_implicit`` never needs NGSolve.
"""
from __future__ import annotations

import math
import time

#: J domains (r1, r2) in units of the clearance rho: q = 1 for r < r1, a smooth step to 0 at r2 (the
#: hand-written code's three domains; r2 < rho keeps the q support off the rim and the plate's edges)
DOMAINS = ((0.05, 0.20), (0.20, 0.50), (0.40, 0.85))


def geometry(case: str, W: float, R: float, s: float, H: float | None = None):
    """The model's OCC face (edges named crack / lig / symx / side / top / rim; vertex ``pin``), the tip
    (x, y) or None, and the clearance rho."""
    from netgen.occ import WorkPlane, gp_Vec2d

    L = W / 2.0
    H = L if H is None else H
    wp = WorkPlane()
    if case == "two":
        wp.MoveTo(R, 0).LineTo(R + s, 0, name="crack").LineTo(L, 0, name="lig").LineTo(L, H, name="side")
        wp.LineTo(0, H, name="top").LineTo(0, R, name="symx").ArcTo(R, 0, gp_Vec2d(1, 0), name="rim")
        tip, rho = (R + s, 0.0), min(s, L - R - s, H)
    elif case == "one":
        wp.MoveTo(R, 0).LineTo(R + s, 0, name="crack").LineTo(L, 0, name="lig").LineTo(L, H, name="side")
        wp.LineTo(-L, H, name="top").LineTo(-L, 0, name="side").LineTo(-R, 0, name="lig")
        wp.ArcTo(R, 0, gp_Vec2d(0, 1), name="rim")
        tip, rho = (R + s, 0.0), min(s, L - R - s, H)
    elif case == "center":
        wp.MoveTo(0, 0).LineTo(s, 0, name="crack").LineTo(L, 0, name="lig").LineTo(L, H, name="side")
        wp.LineTo(0, H, name="top").LineTo(0, 0, name="symx")
        tip, rho = (s, 0.0), min(s, L - s, H)
    elif case == "nocrack":
        wp.MoveTo(R, 0).LineTo(L, 0, name="lig").LineTo(L, H, name="side")
        wp.LineTo(0, H, name="top").LineTo(0, R, name="symx").ArcTo(R, 0, gp_Vec2d(1, 0), name="rim")
        tip, rho = None, None
    else:
        raise ValueError(f"case: unknown {case!r} (two, one, center, nocrack)")
    face = wp.Face()
    if case == "one":
        face.vertices.Nearest((-L, 0, 0)).name = "pin"
    return face, tip, rho


def make_mesh(case, W, R, s, H=None, *, order=4, h=1.0, h_tip=0.02, hp_levels=8):
    """Curved netgen mesh of the model; ``h`` scales every mesh size (the h-study's factor)."""
    import ngsolve as ng
    from netgen.occ import OCCGeometry

    face, tip, rho = geometry(case, W, R, s, H)
    point = tip if tip is not None else (R, 0.0)
    v = face.vertices.Nearest((point[0], point[1], 0))
    v.maxh = h * h_tip * (rho if tip is not None else R)
    if tip is not None and hp_levels:
        v.hpref = 1
    for e in face.edges:
        if e.name == "rim":
            e.maxh = 0.1 * R * h
    mesh = ng.Mesh(OCCGeometry(face, dim=2).GenerateMesh(maxh=W / 16.0 * h, grading=0.3))
    if tip is not None and hp_levels:
        mesh.RefineHP(hp_levels, factor=0.125)
    mesh.Curve(max(order, 2))
    return mesh, tip, rho


def stress(strain, E, nu):
    """Plane-stress Hooke's law on an NGSolve strain (2 x 2 coefficient function)."""
    import ngsolve as ng

    return E / (1 + nu) * strain + E * nu / (1 - nu ** 2) * ng.Trace(strain) * ng.Id(2)


def j_domain(mesh, u, sig, tip, r1, r2, order):
    """J of a crack along +x with its tip at ``tip`` by the equivalent domain integral over the mesh
    (Shih, Moran & Nakamura 1986):  int (sigma_ij u_j,1 - W delta_1i) q_,i dA,  q the FE interpolant (H1 of
    ``order``) of 1 - smoothstep((r - r1) / (r2 - r1)), r the distance to the tip.  Crack faces free,
    ligament y = 0 symmetric or the full plane: no boundary terms."""
    import ngsolve as ng

    r = ng.sqrt((ng.x - tip[0]) ** 2 + (ng.y - tip[1]) ** 2)
    t = (r - r1) / (r2 - r1)
    q = ng.GridFunction(ng.H1(mesh, order=order))
    q.Set(ng.IfPos(t, ng.IfPos(1 - t, 1 - t * t * (3 - 2 * t), 0), 1))
    gu = ng.Grad(u)                                         # gu[i, j] = du_i / dx_j
    eps = ng.Sym(gu)
    s = sig(eps)
    wd = 0.5 * ng.InnerProduct(s, eps)
    u1 = ng.CF((gu[0, 0], gu[1, 0]))
    gq = ng.grad(q)
    return ng.Integrate((s * u1) * gq - wd * gq[0], mesh, order=3 * order + 2)


def solve(case, W, s, *, R=1.0, E=1000.0, nu=0.3, sigma=1.0, H=None, order=4, h=1.0, h_tip=0.02,
          hp_levels=8, domains=DOMAINS):
    """One model: dict with F = K_I / (sigma sqrt(pi s)), K_I, the F of each domain and their spread
    (crack cases), or the hoop stress sigma_yy / sigma at (R, 0) (``nocrack``); ndof, elements, seconds."""
    import ngsolve as ng

    t0 = time.process_time()
    mesh, tip, rho = make_mesh(case, W, R, s, H, order=order, h=h, h_tip=h_tip, hp_levels=hp_levels)
    kw = dict(dirichletx="symx", dirichlety="lig") if case != "one" else dict(dirichlety="lig",
                                                                               dirichletx_bbnd="pin")
    fes = ng.VectorH1(mesh, order=order, **kw)
    u, v = fes.TnT()

    def sig(e):
        return stress(e, E, nu)

    a = ng.BilinearForm(ng.InnerProduct(sig(ng.Sym(ng.Grad(u))), ng.Sym(ng.Grad(v))) * ng.dx, symmetric=True)
    f = ng.LinearForm(sigma * v[1] * ng.ds("top"))
    a.Assemble()
    f.Assemble()
    gfu = ng.GridFunction(fes)
    gfu.vec.data = a.mat.Inverse(fes.FreeDofs(), inverse="sparsecholesky") * f.vec
    out = dict(case=case, W=W, s=s, order=order, h=h, hp_levels=hp_levels, ndof=sum(fes.FreeDofs()),
               nel=mesh.ne)
    if tip is None:
        s_h = sig(ng.Sym(ng.Grad(gfu)))
        out["hoop"] = s_h[1, 1](mesh(R, 0.0)) / sigma           # sigma_yy at the rim point on the x axis
    else:
        Js = [2.0 * j_domain(mesh, gfu, sig, tip, r1 * rho, r2 * rho, order) for r1, r2 in domains]
        norm = sigma * math.sqrt(math.pi * s)
        Ks = [math.sqrt(E * J) for J in Js]
        K = sum(Ks) / len(Ks)
        out.update(K=K, F=K / norm, F_domains=[k / norm for k in Ks], spread=(max(Ks) - min(Ks)) / K)
    out["cpu"] = time.process_time() - t0
    return out
