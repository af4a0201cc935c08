"""Thin plates (issue 16): simply supported square (all four edges, mirror layers), uniform pressure, E = 1, nu = 0.3:
centre deflection of the PD plate against Navier's series (Kirchhoff + the Mindlin shear term).

    python3 validation/thin_navier.py --alpha 0 0.25 0.5 1 --cases 100:41 1000:41 1000:81 1000:161
"""
from __future__ import annotations

import argparse
import math

import numpy as np

from pd_implicit.gallery import simply_supported_square
from pd_implicit.pipeline import run
from pd_implicit.scene import load_scene_text
from pd_implicit.study import timed
from pd_implicit.verification.closed_form import navier_mindlin

E, NU, KS, P, A = 1.0, 0.3, 5.0 / 6.0, 1.0, 1.0


def navier(h: float, a: float = A) -> tuple[float, float]:
    """(Mindlin, Kirchhoff) centre deflection, hard-SS Navier series (the mirror layer's symmetry); Kirchhoff is the
    same series without the shear term (k_s = infinity)."""
    return tuple(float(navier_mindlin(0.0, 0.0, a, a, h, E=E, nu=NU, p=P, ks=ks)[0]) for ks in (KS, math.inf))


def wmax(h: float, n: int, alpha: float | None, rtol: float = 1e-8) -> tuple[float, bool]:
    """The deflection at the point nearest the centre on n x n points (``alpha``: the shear stabilisation)."""
    text = simply_supported_square(spacing=A / n, thickness=h, width=A, E=E, nu=NU, pressure=P, method="direct",
                                   rtol=rtol)
    r = run(load_scene_text(text, [] if alpha is None else [f"discretization.shear_stabilization={alpha!r}"]))
    k = int(np.argmin(np.hypot(*r.grid.points.T)))
    return float(r.u[k, 2]), bool(r.converged)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--alpha", type=float, nargs="+", default=[0.0])
    ap.add_argument("--cases", nargs="+", default=["100:41", "1000:41", "1000:81", "1000:161"])
    args = ap.parse_args(argv)
    print("| alpha | W/h | points a side | h/dx | w_max / Navier (Mindlin) | Navier Mindlin / Kirchhoff | converged | s |")
    print("|---|---|---|---|---|---|---|---|")
    for alpha in args.alpha:
        for c in args.cases:
            wh, n = c.split(":")
            wh, n = float(wh), int(n)
            h = A / wh
            (w, ok), seconds, _ = timed(wmax, h, n, alpha)
            wm, wk = navier(h)
            print(f"| {alpha:g} | {wh:g} | {n} | {h * n / A:.3g} | {w / wm:.4f} | {wm / wk:.5f} | "
                  f"{'yes' if ok else 'NO'} | {seconds:.1f} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
