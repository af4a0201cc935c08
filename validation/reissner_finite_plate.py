"""Recompute pd_implicit/verification/references/reissner_finite_plate_fe.csv (F1 of the seed's 4.4 plate: 10 x 10 mm,
hard simple support top and bottom, free sides) with NGSolve (pd_implicit.verification.fe.plate.finite_plate_F1),
J by the domain integral 0.1-0.4 mm, mesh levels 1-3 (element order 3-5, hp-graded tip), and compare with the stored
values (made by the hand-written MITC4 of validation/mindlin_fe.py at 74c3786).  ``--one``: a single case of that
function (--levels' last), printed as JSON, e.g. the free-free W = 40 plate, the infinite-plate check.

    /tmp/fevenv/bin/python validation/reissner_finite_plate.py [--levels 1 2 3] [--h-over-a 0.1 1]
    /tmp/fevenv/bin/python validation/reissner_finite_plate.py --one 0.3 0.5 40 free --levels 2
"""
from __future__ import annotations

import argparse
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "pd_implicit",
                                "verification"))
from fe import plate  # noqa: E402  (standalone: the FE venv needs neither numba nor pd_implicit's other deps)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--h-over-a", type=float, nargs="+", default=[0.1, 0.5, 1.0, 2.0, 4.0])
    ap.add_argument("--levels", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--domain", default="0.1-0.4")
    ap.add_argument("--one", nargs=4, metavar=("NU", "H", "W", "SUPPORT"), help="one case (SUPPORT: ss or free)")
    args = ap.parse_args(argv)
    if args.one:
        nu, h, W, support = args.one
        out = plate.finite_plate_F1(nu=float(nu), h=float(h), W=float(W), L=float(W), support=support,
                                    level=args.levels[-1])
        print(json.dumps(out))
        return 0
    ref = {float(r["h_over_a"]): r for r in plate.stored("reissner_finite_plate_fe.csv")}
    print(f"# {plate.versions()}; F1 by level {args.levels} (DOFs, s); change of the last level; stored; rel diff")
    worst = {}
    for ha in args.h_over_a:
        for nu in (0.3, 0.0):
            res = [(o["F1"][args.domain], o["ndof"], t, o["F1"])
                   for o, t in plate.by_level(plate.finite_plate_F1, args.levels, nu=nu, h=0.5 * ha)]
            st = float(ref[ha][f"F1_nu{nu:.1f}"]) if ha in ref else float("nan")
            f = res[-1][0]
            spread = max(res[-1][3].values()) - min(res[-1][3].values())
            worst[f"F1_nu{nu:.1f}"] = max(worst.get(f"F1_nu{nu:.1f}", 0.0), abs(f / st - 1))
            print(f"h/a {ha:g} nu {nu}: " + "; ".join(f"L{lv} {F:.6f} ({n}, {t:.0f} s)" for lv, (F, n, t, _) in
                                                       zip(args.levels, res))
                  + f"; change {f / res[-2][0] - 1:+.1e}; domains spread {spread:.1e}; stored {st:.4f}; "
                    f"diff {f / st - 1:+.1e}", flush=True)
    print("# max |rel diff| against the stored values: " + ", ".join(f"{k} {v:.1e}" for k, v in worst.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
