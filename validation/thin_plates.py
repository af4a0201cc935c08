"""Thin plates: the EDI's K1 against the discrete model's own energy release rate, h/dx from 20 to 0.05.

The seed's central crack; per thickness two solves (the crack as given, both tips one spacing longer) give
``G = -(Pi(a + dx) - Pi(a)) / (2 dx)``, ``Pi = -f.u/2``, ``K1_G = sqrt(E h^3 G / (12 pi))`` against the EDI (domain
4-10, mean of the two solves) with the bonds' own shear strains (the default) and with the point-wise ``grad w + phi``,
and the default's spread over domains 4-8, 4-10, 6-12. Method and figures: docs/stability.md ("Is the thin-plate K1
right?").

    python -m validation.thin_plates [--grids 40 80] [--ratios 20 5 1 0.5 0.2 0.1 0.05]
"""
from __future__ import annotations

import argparse
import math
import os
import time

import numpy as np

from pd_implicit.post.fracture import energy_release_rate, fracture_parameters
from pd_implicit.pipeline import run
from pd_implicit.post.resultants import result_kinematics
from pd_implicit.scene import load_scene_text
from pd_implicit.gallery import central_crack

E = 1.0e6
DOMAINS = [(4, 8), (4, 10), (6, 12)]


def solves(dx: float, h: float, rtol: float, alpha: float | None = None, method: str = "auto"):
    """The two solves (the crack as given, both tips one spacing on; ``alpha``: the shear stabilisation), the
    model's energy release rate G, K1 of a J, and each solve's J_plate over ``DOMAINS`` (also validation/thin_cracked.py)."""
    texts = [central_crack(spacing=dx, thickness=h, crack_ratio=c, rtol=rtol, method=method)
             for c in (0.3, 0.3 + dx)]   # crack_ratio = 2a/W with W = 2: half-length 0.3 and 0.3 + dx
    if alpha is not None:
        texts = [t.replace("horizon = 3.015\n", f"horizon = 3.015\nshear_stabilization = {alpha!r}\n") for t in texts]
        assert all("shear_stabilization" in t for t in texts)
    rs = [run(load_scene_text(t)) for t in texts]
    G = energy_release_rate(rs[0].external_work(), rs[1].external_work(), dx)
    kfac = E * h**3 / (12 * math.pi)
    k = lambda j: math.copysign(math.sqrt(kfac * abs(j)), j)  # noqa: E731
    return rs, G, k, [np.array(fracture_parameters(r, domains=DOMAINS)[0]["J_plate"]) for r in rs]


def one(n: int, h_over_dx: float, rtol: float):
    dx = 2.0 / n
    h = h_over_dx * dx
    t = time.perf_counter()
    rs, G, k, bond = solves(dx, h, rtol)
    point = [fracture_parameters(r, domains=[(4, 10)], kin=result_kinematics(r, shear="pointwise"))[0]["J_plate"][0]
             for r in rs]
    jb = 0.5 * (bond[0] + bond[1])
    kb = np.array([k(v) for v in jb])
    return dict(G=G, K1_G=k(G), K1_bond=kb[1], spread=(kb.max() - kb.min()) / abs(kb[1]),
                K1_point=k(0.5 * (point[0] + point[1])), converged=all(r.converged for r in rs),
                method="/".join(sorted({r.blocks["out_of_plane"].result.method
                                        + (f" ({r.blocks['out_of_plane'].result.backend})"
                                           if r.blocks["out_of_plane"].result.backend else "") for r in rs})),
                seconds=time.perf_counter() - t)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grids", type=int, nargs="+", default=[40, 80])
    ap.add_argument("--ratios", type=float, nargs="+", default=[20, 5, 1, 0.5, 0.2, 0.1, 0.05])
    ap.add_argument("--rtol", type=float, default=1e-8)
    args = ap.parse_args(argv)
    print(f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; load average {os.getloadavg()[0]:.1f}")
    print("| grid | h/dx | W/2h | K1 from G | EDI K1 (bond shear) | vs G | spread over domains | "
          "EDI K1 (grad w + phi) | vs G | solver | converged | time s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for n in args.grids:
        for r in args.ratios:
            o = one(n, r, args.rtol)
            dx = 2.0 / n
            print(f"| {n} x {n} | {r:g} | {1.0 / (r * dx):g} | {o['K1_G']:.5f} | {o['K1_bond']:.5f} | "
                  f"{o['K1_bond'] / o['K1_G'] - 1:+.2%} | {o['spread']:.1%} | {o['K1_point']:.5f} | "
                  f"{o['K1_point'] / o['K1_G'] - 1:+.1%} | {o['method']} | {'yes' if o['converged'] else '**no**'} | "
                  f"{o['seconds']:.1f} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
