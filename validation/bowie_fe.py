#!/usr/bin/env python3
"""Bowie's radial crack(s) at a circular hole in a finite square plate: the NGSolve recomputation of
pd_implicit/verification/references/bowie_fe.csv (pd_implicit/verification/fe/plane.py does the work).

  python validation/bowie_fe.py --table                     # every stored row: mesh study + diff vs stored F
  python validation/bowie_fe.py --case two --W 20 --s 0.5 --order 2 3 4 5 6 --h 1 0.5   # one study
  python validation/bowie_fe.py --checks                    # Kirsch hoop, Tada centre crack, small crack
Needs NGSolve (pip install pd-implicit[reference]); imports fe/ standalone, so numba etc. are not needed.
"""
import argparse
import math
import os
import pathlib
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "pd_implicit",
                                "verification"))
from fe import plane, plate  # noqa: E402  (as validation/reissner_finite_plate.py)


def stored():
    rows = plate.stored("bowie_fe.csv")
    return {(r["case"], float(r["W_over_R"]), float(r["s_over_R"])): float(r["F"]) for r in rows}


def study(case, W, s, grid, **kw):
    """F over the (order, h) grid; returns the list of results (the last one is the finest)."""
    out = []
    for order, h in grid:
        o = plane.solve(case, W, s, order=order, h=h, **kw)
        out.append(o)
        v = o.get("F", o.get("hoop"))
        print(f"  {case} W={W:g} s={s:g} p={order} h={h:g} ndof={o['ndof']:6d} value={v:.7f} "
              f"spread={o.get('spread', 0):.1e} cpu={o['cpu']:.2f}s", flush=True)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--case", default="two", choices=["two", "one", "center", "nocrack"])
    ap.add_argument("--W", type=float, nargs="+", default=[20.0])
    ap.add_argument("--H", type=float, default=None)
    ap.add_argument("--s", type=float, nargs="+", default=[0.5])
    ap.add_argument("--order", type=int, nargs="+", default=[4, 5, 6])
    ap.add_argument("--h", type=float, nargs="+", default=[0.5])
    ap.add_argument("--table", action="store_true", help="every row of bowie_fe.csv")
    ap.add_argument("--checks", action="store_true", help="Kirsch, Tada and small-crack checks")
    ap.add_argument("--out", help="write the rows (F at every (order, h), J spread, DOFs, stored F) to this CSV")
    a = ap.parse_args()
    grid = [(p, h) for h in a.h for p in a.order]
    if a.checks:
        hoop = {W: study("nocrack", W, 0.0, grid)[-1]["hoop"] for W in (20.0, 40.0, 80.0)}
        c = (hoop[80.0] * 80 ** 2 - hoop[40.0] * 40 ** 2) / (80 ** 2 - 40 ** 2)
        print(f"hoop at (R,0): {hoop}; 1/W^2-extrapolated {c:.5f} (Kirsch 3)")
        tada = (1 - 0.025 * 0.09 + 0.06 * 0.3 ** 4) * math.sqrt(1 / math.cos(math.pi * 0.3 / 2))
        for H in (30.0, 10.0):
            F = study("center", 20.0, 3.0, grid, H=H)[-1]["F"]
            print(f"centre crack a/b = 0.3, H = {H / 10:g} b: F = {F:.5f} (Tada, infinite strip: {tada:.5f}, "
                  f"{F / tada - 1:+.2%})")
        Fs = [study("two", 80.0, s, grid)[-1]["F"] for s in (0.01, 0.02, 0.05)]
        # quadratic through the three points, evaluated at s = 0
        x = (0.01, 0.02, 0.05)
        F0 = sum(Fs[i] * math.prod(-x[j] / (x[i] - x[j]) for j in range(3) if j != i) for i in range(3))
        print(f"small crack W/R=80: F = {Fs}; F(0) = {F0:.4f} vs 1.1215 * hoop(80) = {1.1215 * hoop[80.0]:.4f}")
        return
    ref = stored()
    runs = sorted(ref) if a.table else [(a.case, W, s) for W in a.W for s in a.s]
    worst = worst_study = 0.0
    lines = ["case,W_over_R,s_over_R," + ",".join(f"F_p{p}_h{h:g}" for p, h in grid)
             + ",J_spread,ndof,F_stored,rel_diff"]
    for case, W, s in runs:
        res = study(case, W, s, grid, H=a.H)
        val = [o.get("F", o.get("hoop")) for o in res]          # nocrack: the hoop stress
        F, dF = val[-1], (val[-1] / val[-2] - 1 if len(res) > 1 else float("nan"))
        diff = F / ref[(case, W, s)] - 1 if (case, W, s) in ref else float("nan")
        worst, worst_study = max(worst, abs(diff)), max(worst_study, abs(dF))
        print(f"{case},{W:g},{s:g}: F = {F:.6f} (last step {dF:+.1e}, spread {res[-1].get('spread', 0):.1e}) "
              f"stored {ref.get((case, W, s), float('nan')):.6f} diff {diff:+.1e}", flush=True)
        lines.append(f"{case},{W:g},{s:g}," + ",".join(f"{v:.7f}" for v in val)
                     + f",{res[-1].get('spread', 0):.1e},{res[-1]['ndof']},{ref.get((case, W, s), float('nan')):.6f},{diff:.1e}")
    print(f"max |F/F_stored - 1| = {worst:.1e}; max |last study step| = {worst_study:.1e}")
    if a.out:
        pathlib.Path(a.out).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
