"""Recompute pd_implicit/verification/references/bending_hole_fe.csv and bending_hole_profile_fe.csv (the bending
stress concentration of a circular hole in a free square Reissner-Mindlin plate, edge moment M on y = +-W/2) with
NGSolve (pd_implicit.verification.fe.plate.bending_hole: quarter model, curved order-k geometry, rim mesh size
<= h / sqrt(10)), mesh levels 1-3 (order 3-5), and compare with the stored values (hand-written covariant MITC4 of
this file at c41cdcf).  The infinite plate's closed form (plate.hole_infinite_plate) is printed beside them.

    /tmp/fevenv/bin/python validation/bending_hole_fe.py [--levels 1 2 3] [--rows 10,20 50,20]
"""
from __future__ import annotations

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "pd_implicit",
                                "verification"))
from fe import plate  # noqa: E402  (standalone: the FE venv needs neither numba nor pd_implicit's other deps)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--levels", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--rows", nargs="+", default=None, help="R_over_h,W_over_R pairs (default: every stored row)")
    args = ap.parse_args(argv)
    ref = {(float(r["R_over_h"]), float(r["W_over_R"])): r for r in plate.stored("bending_hole_fe.csv")}
    prof = {}
    for r in plate.stored("bending_hole_profile_fe.csv"):
        prof.setdefault(float(r["R_over_h"]), []).append((float(r["x_over_R"]), float(r["Myy_over_M"])))
    rows = [tuple(map(float, s.split(","))) for s in args.rows] if args.rows else list(ref)
    print(f"# {plate.versions()}; SCF and M_tt_90 by level {args.levels} (DOFs, s); change of the last level; "
          "stored; rel diff; profile max |diff| (W/R = 20, finest level); infinite-plate closed form")
    worst = {}
    for Roh, WoR in rows:
        xq = np.array([x for x, _ in prof[Roh]]) if WoR == 20.0 and Roh in prof else None
        res = plate.by_level(plate.bending_hole, args.levels, R_over_h=Roh, W_over_R=WoR, profile_x=xq)
        fin, prev = res[-1][0], res[-2][0]
        st = ref[(Roh, WoR)]
        line = f"R/h {Roh:g} W/R {WoR:g}:"
        for key in ("SCF", "M_tt_90"):
            s = float(st[key])
            worst[key] = max(worst.get(key, 0.0), abs(fin[key] / s - 1))
            line += (f" {key} " + "/".join(f"{o[key]:.6f}" for o, _ in res)
                     + f" (change {fin[key] / prev[key] - 1:+.1e}) stored {s:.5f} diff {fin[key] / s - 1:+.1e};")
        if xq is not None:
            # the stored profile's x = R point is its Gauss-point extrapolation (SCF_gp), hence reported apart
            dp = np.abs(fin["profile"] - np.array([v for _, v in prof[Roh]]))[1:]
            worst["profile"] = max(worst.get("profile", 0.0), float(dp.max()))
            line += (f" profile x > R max|diff| {dp.max():.1e} at x/R = {xq[1 + np.argmax(dp)]:.3f} (change "
                     f"{np.abs(fin['profile'] - prev['profile'])[1:].max():.1e});")
        ana = plate.hole_infinite_plate(Roh)
        print(line + f" DOFs {fin['ndof']} ({res[-1][1]:.0f} s); infinite plate {ana['SCF']:.5f}", flush=True)
    print("# max |diff| against the stored values (SCF, M_tt_90 relative; profile absolute, in M): "
          + ", ".join(f"{k} {v:.1e}" for k, v in worst.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
