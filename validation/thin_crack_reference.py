"""Reference for the suite's ``thin-crack`` case (issue 16): the seed's central crack (2a/W = 0.3, 2 x 2 mm,
pressure, SS top and bottom, E = 1e6, nu = 0.3) at W/2h = 20, 100, 200 and 400 on a fine grid with h/dx >= 1 (the
shear term uncapped there), solved twice (a and a + dx) for the EDI's F1 and the F1 of the model's own energy
release rate. Writes ``pd_implicit/verification/references/thin_crack_fine.csv`` (package data, with its method
in the header).

    python3 validation/thin_crack_reference.py [--points 1000] [--workers N]
"""
from __future__ import annotations

import argparse
import math
import os
import platform
import time

from pd_implicit.post.fracture import energy_release_rate
from pd_implicit.scene import load_scene_text
from pd_implicit.study import add_dask_arguments, run_tasks, write_csv
from pd_implicit.verification.case import Point
from pd_implicit.verification.cases.thin_crack import _edi_over_g, _f1_thin, _thin_crack
from pd_implicit.verification.runner import solve_record

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(os.path.dirname(HERE), "pd_implicit", "verification", "references", "thin_crack_fine.csv")
E, W, P = 1.0e6, 2.0, 1.0


def _task(task):
    ratio, n = task
    h, dx = W / (2 * ratio), W / n
    texts = _thin_crack(spacing=dx, thickness=h, domains=((4, 10),), pair=True)
    t = time.perf_counter()
    recs = [solve_record(x) for x in texts]
    scene = load_scene_text(texts[0])
    p = Point(f"W/2h={ratio:g}", h / dx, {})
    f1 = _f1_thin(p, recs, scene)
    ratio_g = _edi_over_g(p, recs, scene)       # the EDI of both solves over G
    G = energy_release_rate(recs[0]["work"], recs[1]["work"], dx)
    a_mid = 0.3 + dx / 2                                # the secant's crack length
    f1_g = math.sqrt(E * h**3 * G / (12 * math.pi)) / (P * (W / 2) ** 2 * math.sqrt(a_mid))
    return dict(W_over_2h=ratio, h=h, points_a_side=n, h_over_dx=h / dx, F1_edi=f1, F1_G=f1_g,
                edi_over_G=ratio_g, dofs=recs[0]["dofs"], converged=int(all(r["converged"] for r in recs)),
                seconds=time.perf_counter() - t)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=1000, help="points a side of the whole plate")
    ap.add_argument("--ratios", type=float, nargs="+", default=[20.0, 100.0, 200.0, 400.0], help="W/2h values")
    add_dask_arguments(ap)
    ap.add_argument("--out", default=OUT)
    args = ap.parse_args(argv)
    rows = {}
    for i, row in run_tasks(_task, [(r, args.points) for r in args.ratios], workers=args.workers,
                            scheduler=args.scheduler):
        rows[i] = row
        print(", ".join(f"{k} = {v:.6g}" if isinstance(v, float) else f"{k} = {v}" for k, v in row.items()),
              flush=True)
    header = ["Computed reference of the suite's thin-crack case (issue 16): validation/thin_crack_reference.py",
              f"--points {args.points}, {time.strftime('%Y-%m-%d')}, {platform.machine()}, pd_implicit's default model "
              "(shear cap inactive: h/dx >= 1).",
              "F1 = K1 / (p (W/2)^2 sqrt(a)) at 2a/W = 0.3: F1_edi from the EDI (domain 4-10, the suite's post-processing);",
              "F1_G from the energy release rate G = (f.u(a + dx) - f.u(a)) / (4 dx) (a secant: normalised at a + dx/2);",
              "edi_over_G: K1 of the EDI (J averaged over the solves at a and a + dx) over K1 from G."]
    write_csv(args.out, [rows[i] for i in sorted(rows)], fmt=".8g", comments=header, lineterminator="\n")
    print(f"wrote {args.out}")
    return 0 if all(r["converged"] for r in rows.values()) else 1


if __name__ == "__main__":
    raise SystemExit(main())
