"""One case of the seed's 4.4 plate (centre crack 2a = 1 mm, edge moment M on y = +-L/2) by NGSolve
(pd_implicit.verification.fe.plate.finite_plate_F1; the hand-written MITC4 that was here is in git history, 74c3786):
hard simple support top and bottom (--support ss) or free-free (--support free, the infinite-plate check).

    /tmp/fevenv/bin/python validation/mindlin_fe.py --nu 0.3 --h 0.5 --W 40 --support free --level 2
"""
from __future__ import annotations

import argparse
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "pd_implicit",
                                "verification"))
from fe import plate  # noqa: E402


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nu", type=float, default=0.3)
    ap.add_argument("--h", type=float, default=0.5)
    ap.add_argument("--W", type=float, default=10.0)
    ap.add_argument("--L", type=float, default=None)
    ap.add_argument("--support", choices=("ss", "free"), default="ss")
    ap.add_argument("--level", type=int, default=2)
    a = ap.parse_args()
    print(json.dumps(plate.finite_plate_F1(nu=a.nu, h=a.h, W=a.W, L=a.L or a.W, support=a.support, level=a.level)))
