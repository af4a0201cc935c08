"""Thin plates: the EDI's K1 against the discrete model's own energy release rate, h/dx from 20 to 0.05.

The seed's central crack; per case two solves (the crack as given, both tips one spacing longer) give
``G = -(Pi(a + dx) - Pi(a)) / (2 dx)``, ``Pi = -f.u/2``, ``K1_G = sqrt(E h^3 G / (12 pi))`` against the EDI (domain
4-10, mean of the two solves) with the bonds' own shear strains (the default) and with the point-wise ``grad w + phi``,
the default's spread over domains 4-8, 4-10, 6-12, and the EDI K1 of the crack as given. Method and figures:
docs/stability.md ("Is the thin-plate K1 right?"); a fixed thickness per shear stabilisation alpha: docs/model.md
("Capped transverse shear").

    python -m validation.thin_plates [--grids 40 80] [--ratios 20 5 1 0.5 0.2 0.1 0.05]
    python -m validation.thin_plates --thickness 0.005 --ratios 0.8 0.4 0.2 0.1 --alpha 0 1   # grid from h/dx
"""
from __future__ import annotations

import argparse
import math

import numpy as np

from pd_implicit.gallery import central_crack
from pd_implicit.pipeline import run
from pd_implicit.post.fracture import energy_release_rate, fracture_parameters, k_from_j
from pd_implicit.post.resultants import result_kinematics
from pd_implicit.scene import load_scene_text
from pd_implicit.study import machine_line, timed

E = 1.0e6
DOMAINS = [(4, 8), (4, 10), (6, 12)]


def solves(dx: float, h: float, rtol: float, alpha: float | None = None, method: str = "auto"):
    """The two solves (the crack as given, both tips one spacing on; ``alpha``: the shear stabilisation, None the
    package's default), the model's energy release rate G, K1 of a J, and each solve's J_plate over ``DOMAINS``."""
    over = [] if alpha is None else [f"discretization.shear_stabilization={alpha!r}"]
    rs = [run(load_scene_text(central_crack(spacing=dx, thickness=h, crack_ratio=c, rtol=rtol, method=method), over))
          for c in (0.3, 0.3 + dx)]   # crack_ratio = 2a/W with W = 2: half-length 0.3 and 0.3 + dx
    G = energy_release_rate(rs[0].external_work(), rs[1].external_work(), dx)
    kfac = E * h**3 / (12 * math.pi)
    J = [np.array(fracture_parameters(r, domains=DOMAINS)[0]["J_plate"]) for r in rs]
    return rs, G, lambda j: k_from_j(j, kfac), J


def one(n: int, h: float, rtol: float, alpha: float | None = None, method: str = "auto"):
    dx = 2.0 / n
    (rs, G, k, bond), seconds, _ = timed(solves, dx, h, rtol, alpha, method)
    point = [fracture_parameters(r, domains=[(4, 10)], kin=result_kinematics(r, shear="pointwise"))[0]["J_plate"][0]
             for r in rs]
    kb = np.array([k(v) for v in 0.5 * (bond[0] + bond[1])])
    blocks = [r.blocks["out_of_plane"].result for r in rs]
    return dict(G=G, K1_G=k(G), K1_bond=kb[1], spread=(kb.max() - kb.min()) / abs(kb[1]),
                K1_point=k(0.5 * (point[0] + point[1])), K1_given=k(bond[0][1]),
                converged=all(r.converged for r in rs),
                method="/".join(sorted({b.method + (f" ({b.backend})" if b.backend else "") for b in blocks})),
                seconds=seconds)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grids", type=int, nargs="+", default=[40, 80])
    ap.add_argument("--ratios", type=float, nargs="+", default=[20, 5, 1, 0.5, 0.2, 0.1, 0.05], help="h/dx")
    ap.add_argument("--thickness", type=float, help="a fixed h instead of --grids: each h/dx its own grid")
    ap.add_argument("--alpha", type=float, nargs="+", default=[None], help="shear stabilisation (default: the package's)")
    ap.add_argument("--rtol", type=float, default=1e-8)
    args = ap.parse_args(argv)
    if args.thickness:   # PARDISO where its factorization fits this machine's memory, else the pd-sa AMG
        cases = [(n, args.thickness, "direct" if 2.0 / n > 0.007 else "amg")
                 for n in (round(2.0 * r / args.thickness) for r in args.ratios)]
    else:
        cases = [(n, r * 2.0 / n, "auto") for n in args.grids for r in args.ratios]
    print(machine_line())
    print("| alpha | grid | h/dx | W/2h | K1 from G | EDI K1 (bond shear) | vs G | spread over domains | "
          "EDI K1 (grad w + phi) | vs G | EDI K1 of the given crack | solver | converged | solves s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for alpha in args.alpha:
        for n, h, method in cases:
            o = one(n, h, args.rtol, alpha, method)
            print(f"| {'default' if alpha is None else f'{alpha:g}'} | {n} x {n} | {h * n / 2.0:g} | {1.0 / h:g} | "
                  f"{o['K1_G']:.5f} | {o['K1_bond']:.5f} | {o['K1_bond'] / o['K1_G'] - 1:+.2%} | {o['spread']:.1%} | "
                  f"{o['K1_point']:.5f} | {o['K1_point'] / o['K1_G'] - 1:+.1%} | {o['K1_given']:.5f} | {o['method']} | "
                  f"{'yes' if o['converged'] else '**no**'} | {o['seconds']:.1f} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
