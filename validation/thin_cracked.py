"""Thin plates (issue 16): the seed's central crack (2a/W = 0.3, 2 x 2 mm, pressure, SS top/bottom, E = 1e6, nu = 0.3)
at a fixed thickness h, for several h/dx: the EDI K1 against the discrete model's own energy release rate
(two solves, tips advanced by one spacing, G = -(Pi(a + dx) - Pi(a)) / (2 dx), Pi = -f.u/2;
K1_G = sqrt(E h^3 G / (12 pi))), as in validation/thin_plates.py, for each shear stabilisation alpha.

    python3 validation/thin_cracked.py --h 0.005 --ratios 0.8 0.4 0.2 0.1 --alpha 0 1
"""
from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from thin_plates import solves  # noqa: E402


def one(h, h_over_dx, alpha, rtol=1e-8):
    dx = h / h_over_dx
    n = round(2.0 / dx)
    dx = 2.0 / n
    t = time.perf_counter()
    # PARDISO where its factorization fits this machine's memory, else the pd-sa AMG (converges at every h/dx)
    rs, G, k, J = solves(dx, h, rtol, alpha, method="direct" if dx > 0.007 else "amg")
    jm = 0.5 * (J[0] + J[1])
    kb = np.array([k(v) for v in jm])
    k0 = k(J[0][1])  # EDI K1 (domain 4-10) of the crack as given
    return dict(n=n, G=G, K1_G=k(G), K1_edi=kb[1], K1_a=k0, spread=(kb.max() - kb.min()) / abs(kb[1]),
                ok=all(r.converged for r in rs), s=time.perf_counter() - t,
                method=rs[0].blocks["out_of_plane"].result.method)


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--h", type=float, default=0.005)
    ap.add_argument("--ratios", type=float, nargs="+", default=[0.8, 0.4, 0.2, 0.1])
    ap.add_argument("--alpha", type=float, nargs="+", default=[0.0])
    args = ap.parse_args(argv)
    print(f"h = {args.h}, W/2h = {1 / args.h:g}")
    print("| alpha | grid | h/dx | K1 from G | EDI K1 (4-10, mean of the two solves) | EDI vs G | spread 4-8/4-10/6-12 "
          "| EDI K1 of the given crack (4-10) | solver | converged | s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for a in args.alpha:
        for r in args.ratios:
            o = one(args.h, r, a)
            print(f"| {a:g} | {o['n']} x {o['n']} | {r:g} | {o['K1_G']:.5f} | {o['K1_edi']:.5f} | "
                  f"{o['K1_edi'] / o['K1_G'] - 1:+.2%} | {o['spread']:.1%} | {o['K1_a']:.5f} | {o['method']} | "
                  f"{'yes' if o['ok'] else 'NO'} | {o['s']:.0f} |", flush=True)


if __name__ == "__main__":
    main()
