"""Symmetry reduction speed-up on the seed's Table 1 scene (issue 8).

Central crack 2a/W = 0.3 in the 2 x 2 mm plate, W/2h = 2, pressure, simply supported top and bottom;
end-to-end time (discretize + assemble + solve + fracture) of the quarter model and of the whole plate,
measured in one run, with the K1 of both (they must agree: it is the same discrete problem).

    python -m validation.bench_symmetry [--spacing 0.00625] [--solver auto]
"""
from __future__ import annotations

import argparse
import time

from pd_implicit.gallery import DEMO_SCENE
from pd_implicit.pipeline import peak_memory_mb, run
from pd_implicit.scene import load_scene_text


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spacing", type=float, default=0.00625)
    ap.add_argument("--solver", default="auto")
    args = ap.parse_args(argv)
    scene = load_scene_text(DEMO_SCENE, [f"discretization.spacing={args.spacing}", f"solver.method=\"{args.solver}\"",
                                         "fracture.domains=[[4, 6], [4, 8], [4, 10]]"])
    # warm the Numba caches on a tiny scene so that neither timing includes compilation
    run(load_scene_text(DEMO_SCENE, ["discretization.spacing=0.1"]))
    rows = []
    for sym in (True, False):
        t = time.perf_counter()
        res = run(scene, symmetry=sym)
        wall = time.perf_counter() - t
        k1 = res.fracture[0]["K1"] if res.fracture else []
        rows.append((sym, wall, res.timings, res.dofs, k1, res.converged))
        print(f"symmetry={'on ' if sym else 'off'} points solved {res.solve_grid.n_real:>7,} DOFs {res.dofs:>8,} "
              f"end-to-end {wall:7.2f} s  ({', '.join(f'{k} {v:.2f}' for k, v in res.timings.items())})  "
              f"K1 {['%.6g' % v for v in k1]}  converged {res.converged}  peak {peak_memory_mb():.0f} MB",
              flush=True)
    on, off = rows
    print(f"speed-up (whole / quarter, end to end): {off[1] / on[1]:.2f}x")
    if on[4] and off[4]:
        dk = max(abs(a - b) / abs(b) for a, b in zip(on[4], off[4]))
        print(f"max relative K1 difference quarter vs whole: {dk:.2e}")


if __name__ == "__main__":
    main()
