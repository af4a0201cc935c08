"""Regenerate pd_implicit/verification/references/reissner_finite_plate_fe.csv: F1 of the seed's 4.4 plate
(10 x 10 mm, hard simple support top and bottom, free sides) by the independent Mindlin FE of
validation/mindlin_fe.py (MITC4), mesh level 4, J by the domain integral 0.1-0.4 mm.

    python3 validation/reissner_finite_plate.py          # about 20 s a solve, 10 solves

Prints the CSV rows (compare them with the committed file); --infinite adds the free-free W = 40 plates that
check the infinite-plate table (reissner_through_crack_bending.csv).
"""
from __future__ import annotations

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from mindlin_fe import solve_case  # noqa: E402

MESH4 = dict(e_min=0.0005, ratio=1.015, e_max=0.03125, n_uniform=12)
MESH3 = dict(e_min=0.001, ratio=1.03, e_max=0.0625, n_uniform=10)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--h-over-a", type=float, nargs="+", default=[0.1, 0.5, 1.0, 2.0, 4.0])
    ap.add_argument("--infinite", action="store_true", help="also the free-free W = 40 plates (mesh 3)")
    args = ap.parse_args(argv)
    print("h_over_a,F1_nu0.3,F1_nu0.0")
    for ha in args.h_over_a:
        row = []
        for nu in (0.3, 0.0):
            o = solve_case(nu=nu, h=0.5 * ha, W=10.0, L=10.0, support="ss", compliance=False, **MESH4)
            row.append(o["F1_J"]["0.1-0.4"])
        print(f"{ha:g},{row[0]:.4f},{row[1]:.4f}", flush=True)
        if args.infinite:
            inf = [solve_case(nu=nu, h=0.5 * ha, W=40.0, L=40.0, support="free", compliance=False, **MESH3)["F1_J"]
                   ["0.1-0.4"] for nu in (0.3, 0.0)]
            print(f"#  free-free W = 40 (infinite-plate check): {inf[0]:.5f}, {inf[1]:.5f}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
