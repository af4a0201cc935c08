"""Kirsch's problem (issue 15): a circular hole of radius R in a free square plate pulled by a uniform stress s
on its top and bottom edges (plane stress, E = 1000, nu = 0.3, h = 0.1). Prints, against the spacing R/dx and
the plate size W/R, the hole's diameter changes (along and across the load), the largest error of the rim's
u_r and u_theta on the points within 0.75 dx of the rim, and the stress along the load at the rim point on the
x axis (the hoop stress concentration), each against Kirsch's infinite-plate fields evaluated at the PD points
(pd_implicit.verification.closed_form: kirsch_u, kirsch_stress_yy), and the rim's concentration as SUMMARY.json
reports it (scf_membrane, pd_implicit.post.rim).  ``--rim-fit`` solves with the optional rim fit
(pd_implicit.core.rim_fit, PD_IMPLICIT_RIM_FIT=1; docs/boundaries.md "The rim fit"); ``--residual`` prints instead
the residual K u of Kirsch's field for the load (tension along y) next to the rim point on the x axis, moments
scheme against rim fit (the fit computed, cached on disk by the package), in units of s h dx.

    python3 validation/kirsch.py --ratios 5 10 20 --widths 20 40
    python3 validation/kirsch.py --rim-fit --ratios 10 20 40 --widths 40     # the rim fit's SCF, kirsch-rim's plate
    python3 validation/kirsch.py --residual --ratios 10 20 40
"""
from __future__ import annotations

import argparse
import math
import os
import time

import numpy as np

from pd_implicit.core import rim_fit
from pd_implicit.core.constants import PDConstants
from pd_implicit.core.correction import surface_factors
from pd_implicit.core.grid import build_grid
from pd_implicit.core.stiffness import assemble
from pd_implicit.gallery import kirsch_plate
from pd_implicit.pipeline import run
from pd_implicit.io.mesh import point_fields
from pd_implicit.post.rim import rim_values
from pd_implicit.scene import load_scene_text
from pd_implicit.verification.cases.holes import _rim_pair
from pd_implicit.verification.closed_form import kirsch_stress_yy, kirsch_u

E, NU, S, R, H = 1000.0, 0.3, 1.0, 1.0, 0.1


def one(ratio: float, width: float) -> dict:
    t0 = time.perf_counter()
    res = run(load_scene_text(kirsch_plate(spacing=R / ratio, width=width * R)))
    pts, u = res.grid.points, res.u
    r = np.hypot(pts[:, 0], pts[:, 1])
    th = np.arctan2(pts[:, 1], pts[:, 0])
    ring = np.flatnonzero(r < R + 0.75 * R / ratio)
    uk = np.array([kirsch_u(pts[k, 0], pts[k, 1]) for k in ring])
    c, s = np.cos(th[ring]), np.sin(th[ring])
    d_ur = (u[ring, 0] - uk[:, 0]) * c + (u[ring, 1] - uk[:, 1]) * s
    d_ut = -(u[ring, 0] - uk[:, 0]) * s + (u[ring, 1] - uk[:, 1]) * c
    scale = 3 * S * R / E
    out = dict(R_over_dx=ratio, W_over_R=width, dofs=res.dofs, converged=res.converged,
               ur_err=float(np.abs(d_ur).max() / scale), ut_err=float(np.abs(d_ut).max() / scale))
    for ax, name in ((1, "along"), (0, "across")):     # the column, then the row (kept), nearest the axes
        row = np.flatnonzero(np.abs(pts[:, 1 - ax] - pts[np.argmin(np.abs(pts[:, 1 - ax])), 1 - ax]) < 1e-9)
        kp, km = row[_rim_pair(pts[row], ax)]       # the points nearest the rim (R = 1) on either side
        d_pd = u[kp, ax] - u[km, ax]
        d_k = kirsch_u(*pts[kp])[ax] - kirsch_u(*pts[km])[ax]
        out[f"diam_{name}_err"] = float(d_pd / d_k - 1)
    k = row[_rim_pair(pts[row], 0)[0]]
    sig = point_fields(res)["N_yy"][k] / H          # as the files carry it (the rim's series next to the hole)
    sig_k = kirsch_stress_yy(*pts[k], s=S, R=R)
    out.update(rim_point=f"({pts[k, 0]:.4g}, {pts[k, 1]:.4g})", sigma=float(sig), sigma_kirsch=float(sig_k),
               sigma_err=float(sig / sig_k - 1), scf=rim_values(res)[0]["scf_membrane"],
               seconds=time.perf_counter() - t0)
    return out


def residual(ratio: float, m: float = 3.015) -> str:
    """The y-tension field's residual near the rim, moments scheme -> rim fit (R = 1, the fit's own small plate)."""
    dx = R / ratio
    delta = m * dx
    coef = rim_fit.fit(R, 0.0, 0.0, dx, m, H, NU)[1]
    sc = rim_fit._local_scene(R, (0.0, 0.0), dx, m, H, NU, margin=7 * delta + 3 * dx)
    g = build_grid(sc)
    x = g.x[:g.n_real]
    fac = surface_factors(g)[0]
    dist = np.hypot(*x.T) - R
    unk, eq = np.flatnonzero(dist < 3 * delta + dx), np.flatnonzero(dist < 4 * delta + 2 * dx)
    near0 = eq[np.abs(np.degrees(np.arctan2(x[eq, 1], x[eq, 0]))) < 15]
    uy = rim_fit.kirsch_modes(x[:, 0], x[:, 1], 1.0, 1.0, NU)[1]
    scale = g.area * H / dx
    fitted = fac.copy()
    fitted[unk, 3:8] = coef
    out = []
    for F in (fac, fitted):
        res = (assemble(g, PDConstants.of_scene(sc), F, 0.0, "in_plane") @ uy.ravel()).reshape(-1, 2)
        out.append((np.abs(res[eq]).max() / scale, np.abs(res[near0]).sum() / scale / (ratio * math.radians(30))))
    return (f"R/dx = {ratio:g}: residual of the y-tension field, moments scheme -> rim fit: largest {out[0][0]:.4f} "
            f"-> {out[1][0]:.4f}; within 15 deg of theta = 0, L1 per spacing of rim {out[0][1]:.4f} -> {out[1][1]:.4f}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ratios", type=float, nargs="+", default=[5.0, 10.0, 20.0], help="R/dx")
    ap.add_argument("--widths", type=float, nargs="+", default=[20.0, 40.0], help="W/R")
    ap.add_argument("--rim-fit", action="store_true", help="solve with the rim fit (PD_IMPLICIT_RIM_FIT=1)")
    ap.add_argument("--residual", action="store_true", help="only the residual of Kirsch's field near the rim")
    args = ap.parse_args(argv)
    if args.residual:
        for q in args.ratios:
            print(residual(q), flush=True)
        return 0
    if args.rim_fit:
        os.environ["PD_IMPLICIT_RIM_FIT"] = "1"
    print(f"rim fit {'on' if rim_fit.enabled() else 'off'}")
    print("| W/R | R/dx | DOFs | diameter along the load | across | max u_r err (/ 3sR/E) | max u_theta err | "
          "sigma_yy at the rim point | Kirsch there | err | rim SCF | s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for w in args.widths:
        for q in args.ratios:
            o = one(q, w)
            print(f"| {w:g} | {q:g} | {o['dofs']:,} | {o['diam_along_err']:+.2%} | {o['diam_across_err']:+.2%} | "
                  f"{o['ur_err']:.2%} | {o['ut_err']:.2%} | {o['sigma']:.4f} at {o['rim_point']} | "
                  f"{o['sigma_kirsch']:.4f} | {o['sigma_err']:+.2%} | {o['scf']:.5f} | {o['seconds']:.0f} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
