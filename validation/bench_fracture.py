"""Cost of the interaction integrals against the EDI on the same result (issue 14's budget: the interaction
integrals of all domains and tips cost at most the EDI's own time again).

    python3 validation/bench_fracture.py [--spacing 0.00625] [--repeats 3] [--scene pressure|tension|inclined]

Solves the seed's central crack (``--scene tension``: a centre crack in tension; ``--scene inclined``: the 4.4 plate's
crack at 45 degrees, ``--spacing`` in mm, e.g. 0.04) once, then times in one process the kinematics, the EDI alone,
``fracture_parameters`` and the same with ``remove_uniform=False``; prints the medians and the ratios to the EDI.
Figures: docs/performance.md, "Fracture post-processing: the interaction integrals".
"""
from __future__ import annotations

import argparse
import statistics

import numpy as np

from pd_implicit.gallery import central_crack, inclined_crack_bending, tension_crack
from pd_implicit.pipeline import run
from pd_implicit.post.fracture import crack_tips, domain_j, domain_weights, fracture_parameters
from pd_implicit.post.gradient import shape_inverse
from pd_implicit.post.resultants import result_kinematics
from pd_implicit.scene import load_scene_text
from pd_implicit.study import machine_line, timed


def edi_only(res):
    sc, g = res.scene, res.grid
    kin = res.kinematics
    Kinv = shape_inverse(g)[0]
    finite = np.all(np.isfinite(kin.grad.reshape(g.n_real, -1)), axis=1)
    for tip, e1 in crack_tips(g.cracks, sc.plate.width, sc.plate.length):
        for r_in, r_out in sc.fracture.domains:
            w = domain_weights(g.points, tip, r_in * g.dx, r_out * g.dx, q_gradient="nonlocal", grid=g, Kinv=Kinv,
                               mask=finite)
            domain_j(kin, g.points, g.dx**2, tip, e1, r_in * g.dx, r_out * g.dx, pressure=sc.pressure, weights=w)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spacing", type=float, default=0.00625)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--scene", choices=("pressure", "tension", "inclined"), default="pressure")
    args = ap.parse_args(argv)
    print(machine_line())
    text = {"pressure": central_crack, "tension": tension_crack,
            "inclined": lambda spacing: inclined_crack_bending(spacing=spacing, angle_deg=45.0)}[args.scene](spacing=args.spacing)
    res = run(load_scene_text(text), fracture=False)
    fracture_parameters(res)                       # warm up (Numba kernels, caches)
    runs = [[timed(result_kinematics, res)[1], timed(edi_only, res)[1], timed(fracture_parameters, res)[1],
             timed(fracture_parameters, res, remove_uniform=False)[1]] for _ in range(args.repeats)]
    kin, edi, both, keep = (statistics.median(v) for v in zip(*runs))
    print(f"{args.scene}: {res.grid.n_real:,} points, 2 tips x {len(res.scene.fracture.domains)} domains")
    print(f"kinematics {kin:.3f} s; EDI alone {edi:.3f} s; EDI + interaction integrals {both:.3f} s; "
          f"interaction integrals {both - edi:.3f} s = {(both - edi) / edi:.2f} x the EDI")
    print(f"without removing the uniform field {keep:.3f} s: the removal (fit and subtraction) {both - keep:.3f} s = "
          f"{(both - keep) / edi:.2f} x the EDI")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
