"""Cost of a crack growth step against a cold solve of the same plate (docs/performance.md, "Crack growth").

The seed's plate at N x N points: a cold ``pipeline.run`` of the grown crack against the growth step reaching it
from the previous one (x0, the reused pd-sa hierarchy, the held check only where ``growth.needs_held_check`` asks),
fracture parameters in both, each timed ``--repeat`` times alternately, the fastest kept (wall and process CPU).
Prints the phases, their shares and the ratio (fastest of each, and per repeat: the step over the cold solve timed
just before it); ``--profile K`` the K costliest functions of one more step (cProfile).

    python3 validation/bench_growth.py [--sizes 160 320] [--repeat 2] [--profile 15] [--full-regrid]
"""
from __future__ import annotations

import argparse
import os
from dataclasses import replace

from pd_implicit import gallery
from pd_implicit.growth import needs_held_check
from pd_implicit.pipeline import run
from pd_implicit.scene import Crack, load_scene_text
from pd_implicit.study import machine_line, timed

PHASES = ("discretize", "assemble", "solve", "fracture", "total")
SUB = ("discretize_grid", "discretize_held", "discretize_symmetry", "discretize_correction")
#: the step rebuilds the grids near the new segments only (grow's default; --full-regrid: build them whole)
REGRID = True


def _grown(scene, da):
    c = scene.cracks[0]
    return replace(scene, cracks=(Crack(start=(c.start[0] - da, c.start[1]), end=(c.end[0] + da, c.end[1])),))


def _step(scene0, scene1, profile: int = 0):
    """The previous step (builds and keeps its hierarchy), then the timed growth step from it, as grow does."""
    cache: dict = {}
    prev = run(scene0, amg_cache=cache)
    used = {b.result.method for b in prev.blocks.values()}
    kw = dict(x0=prev.u, amg_cache=cache, method=used.pop() if len(used) == 1 else None,
              held=needs_held_check(scene0, scene1), previous=(prev.grid, prev.solve_grid, prev.scene.loads) if REGRID else None)
    if profile:
        import cProfile
        import pstats

        pr = cProfile.Profile()
        pr.runcall(run, scene1, **kw)
        pstats.Stats(pr).sort_stats("tottime").print_stats(profile)
        return None
    return timed(run, scene1, **kw)


def bench(n: int, repeat: int, profile: int = 0) -> dict:
    dx = 2.0 / n
    scene0 = load_scene_text(gallery.central_crack(spacing=dx, domains=[(4, 6), (4, 8), (4, 10)]))
    scene1 = _grown(scene0, 2 * dx)                    # one step of two spacings per tip
    cold, step, its = [], [], {}
    for _ in range(repeat):
        for kind, times in (("cold", cold), ("step", step)):
            r, wall, cpu = timed(run, scene1) if kind == "cold" else _step(scene0, scene1)
            times.append((wall, r.timings, cpu))
            its[kind] = {b: s.result.iterations for b, s in r.blocks.items()}
    c = min(cold, key=lambda x: x[0])
    s = min(step, key=lambda x: x[0])
    cpu = (min(x[2] for x in cold), min(x[2] for x in step))
    if profile:
        _step(scene0, scene1, profile)
    # each repeat's step over the cold solve timed just before it: the machine's drift (its speed moves by 25 % within
    # minutes) shifts both of a pair alike
    pairs = sorted(st[0] / co[0] for co, st in zip(cold, step))
    return {"n": n, "cold": c, "step": s, "iterations": its, "dofs": r.dofs, "cpu": cpu, "pairs": pairs}


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sizes", type=int, nargs="+", default=[160, 320])
    p.add_argument("--repeat", type=int, default=2)
    p.add_argument("--profile", type=int, default=0, metavar="K")
    p.add_argument("--full-regrid", action="store_true", help="the step builds its grids whole (as before 2026-12-24)")
    args = p.parse_args()
    global REGRID
    REGRID = not args.full_regrid
    run(load_scene_text(gallery.central_crack(spacing=2.0 / 40)))          # compile the kernels
    print(f"{machine_line()}; OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}")
    for n in args.sizes:
        b = bench(n, args.repeat, args.profile)
        print(f"{n} x {n} points ({b['dofs']:,} DOFs solved): CG iterations cold {b['iterations']['cold']}, "
              f"growth step {b['iterations']['step']}")
        for name, (wall, tm, _cpu) in (("cold solve", b["cold"]), ("growth step", b["step"])):
            print(f"  {name:12s} wall {wall:7.2f} s  " + "  ".join(f"{k} {tm.get(k, 0.0):6.2f}" for k in PHASES)
                  + "  (" + ", ".join(f"{k[11:]} {tm.get(k, 0.0):.3f}" for k in SUB) + ")")
        print(f"  growth step / cold solve = {b['step'][0] / b['cold'][0]:.2f} (wall), solve phase "
              f"{b['step'][1]['solve'] / b['cold'][1]['solve']:.2f}, assemble phase "
              f"{b['step'][1]['assemble'] / max(b['cold'][1]['assemble'], 1e-9):.2f}; process (CPU) time "
              f"{b['cpu'][1]:.2f} / {b['cpu'][0]:.2f} s = {b['cpu'][1] / b['cpu'][0]:.2f} (fastest of each)")
        pr = b["pairs"]
        print(f"  per repeat (step over the cold solve just before it, wall): median {pr[len(pr) // 2]:.2f}, "
              + ", ".join(f"{x:.2f}" for x in pr))
        tot = b["step"][1]["total"]
        print("  share of the step: " + ", ".join(f"{k} {b['step'][1].get(k, 0.0) / tot:.0%}" for k in PHASES[:-1])
              + f"; the step's solve phase alone is {b['step'][1]['solve'] / b['cold'][0]:.2f} of the cold solve")


if __name__ == "__main__":
    main()
