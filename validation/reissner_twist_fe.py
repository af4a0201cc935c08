"""Recompute pd_implicit/verification/references/reissner_twist_fe.csv (the infinite Reissner plate's K2, K3 under a
remote twist M_xy = T, through crack |x| < a) with NGSolve (pd_implicit.verification.fe.plate.twist_K; the model:
docs/references.md, "Formulation") and compare with the stored values (hand-written MITC4 of this file at b6397f8).
Per row: the mesh levels at W = 80 (the change of the last is the mesh study), the finest at W = 40 for the
plate-size correction, F(infinity) = F(80) + (F(80) - F(40)) / 3 at the finest level (1/W^2).

    /tmp/fevenv/bin/python validation/reissner_twist_fe.py [--levels 2 3] [--h-over-a 0.1 1] [--nu 0.3]
"""
from __future__ import annotations

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "pd_implicit",
                                "verification"))
from fe import plate  # noqa: E402  (standalone: the FE venv needs neither numba nor pd_implicit's other deps)

HA = [0.1, 0.25, 0.5, 1.0, 2.0, 4.0]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--h-over-a", type=float, nargs="+", default=HA)
    ap.add_argument("--nu", type=float, nargs="+", default=[0.3, 0.0])
    ap.add_argument("--levels", type=int, nargs="+", default=[2, 3])
    ap.add_argument("--domain", default="0.1-0.4")
    args = ap.parse_args(argv)
    ref = {float(r["h_over_a"]): r for r in plate.stored("reissner_twist_fe.csv")}
    print(f"# {plate.versions()}; W = 80 by level {args.levels}, W = 40 at level {args.levels[-1]}; domain "
          f"{args.domain}; F(inf) = F(80) + (F(80) - F(40)) / 3 at L{args.levels[-1]}")
    worst = {}
    for ha in args.h_over_a:
        for nu in args.nu:
            t0 = time.perf_counter()
            run = {(lv, 80.0): plate.twist_K(nu=nu, h=0.5 * ha, W=80.0, level=lv) for lv in args.levels}
            lo, hi = args.levels[0], args.levels[-1]
            run[(hi, 40.0)] = plate.twist_K(nu=nu, h=0.5 * ha, W=40.0, level=hi)
            d = {k: o[args.domain] for k, o in run.items()}
            line = f"h/a {ha:g} nu {nu}: DOFs {run[(hi, 80.0)]['ndof']}, {time.perf_counter() - t0:.0f} s;"
            for key in ("F2", "F3"):
                inf = d[(hi, 80.0)][key] + (d[(hi, 80.0)][key] - d[(hi, 40.0)][key]) / 3
                st = float(ref[ha][f"{key}_nu{nu:.1f}"])
                col = f"{key}_nu{nu:.1f}"
                worst[col] = max(worst.get(col, 0.0), abs(inf / st - 1))
                line += (f" {key} " + "/".join(f"{d[(lv, 80.0)][key]:.6g}" for lv in args.levels)
                         + f" (mesh {d[(hi, 80.0)][key] / d[(lo, 80.0)][key] - 1:+.1e}, W {inf / d[(hi, 80.0)][key] - 1:+.1e})"
                         f" inf {inf:.6g} stored {st:.5g} diff {inf / st - 1:+.1e};")
            spread = [o["eq41_over_J"] for o in run[(hi, 80.0)].values() if isinstance(o, dict)]
            print(line + f" Eq41/J {min(spread):.5f}-{max(spread):.5f}", flush=True)
    print("# max |rel diff| against the stored values: " + ", ".join(f"{k} {v:.1e}" for k, v in worst.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
