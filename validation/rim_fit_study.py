"""The rim fit (pd_implicit.core.rim_fit, the option PD_IMPLICIT_RIM_FIT=1; docs/boundaries.md "The rim fit"):
the rim concentration with and without it, and the residual of Kirsch's field for the load (tension along y) that
the fit leaves next to the rim point on the x axis.

    python3 validation/rim_fit_study.py scf kirsch 10 20 40          # SCF, W/R = 40 (kirsch-rim's plate)
    python3 validation/rim_fit_study.py scf bend 10 20 40            # M_tt concentration, R/h = 10, W/R = 20
    python3 validation/rim_fit_study.py residual 10 20 40            # K u of Kirsch's field near theta = 0

``scf`` runs with the fit when PD_IMPLICIT_RIM_FIT=1 is set, else without; ``residual`` always computes the fit
(cached on disk by the package).  Units of the residual: s h dx (the point load of the far-field stress).
"""
from __future__ import annotations

import math
import sys
import time

import numpy as np

from pd_implicit import gallery
from pd_implicit.core import rim_fit
from pd_implicit.core.constants import PDConstants
from pd_implicit.core.correction import surface_factors
from pd_implicit.core.grid import build_grid
from pd_implicit.core.stiffness import assemble
from pd_implicit.pipeline import run
from pd_implicit.post.rim import rim_values
from pd_implicit.scene import load_scene_text

M, H, NU = 3.015, 0.1, 0.3


def scf(case: str, ratios) -> None:
    for r in ratios:
        t0 = time.time()
        if case == "kirsch":
            txt = gallery.kirsch_plate(spacing=1.0 / r, width=40.0, method="direct" if r <= 10 else "amg")
            key = "scf_membrane"
        else:
            txt = gallery.bending_hole_plate(spacing=1.0 / r, thickness=H, width=20.0)
            key = "scf_bending"
        hv = rim_values(run(load_scene_text(txt), fracture=False))[0]
        print(f"{case} R/dx = {r:g}, rim fit {'on' if rim_fit.enabled() else 'off'}: {key} = {hv[key]:.5f} "
              f"({time.time() - t0:.0f} s)", flush=True)


def residual(ratios) -> None:
    for r in ratios:
        dx = 1.0 / r
        delta = M * dx
        pos, coef, rep = rim_fit.fit(1.0, 0.0, 0.0, dx, M, H, NU)
        sc = rim_fit._local_scene(1.0, (0.0, 0.0), dx, M, H, NU, margin=7 * delta + 3 * dx)
        g = build_grid(sc)
        n = g.n_real
        x = g.x[:n]
        fac, _, _ = surface_factors(g)
        consts = PDConstants.of_scene(sc)
        dist = np.hypot(*x.T) - 1.0
        unk = np.flatnonzero(dist < 3 * delta + dx)
        eq = np.flatnonzero(dist < 4 * delta + 2 * dx)
        near0 = eq[np.abs(np.degrees(np.arctan2(x[eq, 1], x[eq, 0]))) < 15]
        uy = rim_fit.kirsch_modes(x[:, 0], x[:, 1], 1.0, 1.0, NU)[1]
        scale = g.area * H / dx
        out = []
        for F in (fac, None):
            if F is None:
                F = fac.copy()
                F[unk, 3:8] = coef
            res = (assemble(g, consts, F, 0.0, "in_plane") @ uy.ravel()).reshape(-1, 2)
            out.append((np.abs(res[eq]).max() / scale, np.abs(res[near0]).sum() / scale / (r * math.radians(30))))
        print(f"R/dx = {r:g}: residual of the y-tension field, moments scheme -> rim fit: largest {out[0][0]:.4f} -> "
              f"{out[1][0]:.4f}; within 15 deg of theta = 0, L1 per spacing of rim {out[0][1]:.4f} -> {out[1][1]:.4f}",
              flush=True)


if __name__ == "__main__":
    what = sys.argv[1]
    if what == "scf":
        scf(sys.argv[2], [float(v) for v in sys.argv[3:]])
    else:
        residual([float(v) for v in sys.argv[2:]])
