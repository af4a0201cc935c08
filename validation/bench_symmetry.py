"""Symmetry reduction speed-up on the seed's Table 1 scene (issues 8 and 30).

End-to-end time of the quarter model and of the whole plate (2a/W = 0.3, W/2h = 2), back to back in one process,
each round the stages ``pd-implicit solve --json`` does (``--fields``: also RESULT.npz), with the K1 of both (the
same discrete problem: they must agree). Wall and CPU time per stage; ``--repeat`` rounds, each its own ratio
(compare the ratios, report the load). Figures: docs/performance.md, "Symmetry reduction".

    python -m validation.bench_symmetry [--spacing 0.00625] [--solver auto] [--repeat 3] [--fields]
"""
from __future__ import annotations

import argparse
import os
import tempfile

from pd_implicit.gallery import DEMO_SCENE
from pd_implicit.pipeline import peak_memory_mb, run
from pd_implicit.scene import load_scene_text
from pd_implicit.study import timed

STAGES = ("discretize", "assemble", "solve", "fracture", "output")


def one(scene, sym: bool, fields: bool, out_dir: str):
    from pd_implicit.io.results import format_summary, summary_dict, write_json, write_npz

    def output():
        summary = summary_dict(res)
        write_json(summary, os.path.join(out_dir, "SUMMARY.json"))
        format_summary(res, summary)
        if fields:
            write_npz(res, os.path.join(out_dir, "RESULT.npz"))

    res, t_run, c_run = timed(run, scene, symmetry=sym)
    _, t_out, c_out = timed(output)
    stages = {k: res.timings.get(k, 0.0) for k in STAGES[:-1]}
    stages["output"] = t_out
    return res, t_run + t_out, c_run + c_out, stages


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spacing", type=float, default=0.00625)
    ap.add_argument("--solver", default="auto")
    ap.add_argument("--repeat", type=int, default=1, help="rounds of (quarter, whole), each with its ratio")
    ap.add_argument("--fields", action="store_true", help="also write RESULT.npz (the whole plate's fields)")
    args = ap.parse_args(argv)
    scene = load_scene_text(DEMO_SCENE, [f"discretization.spacing={args.spacing}", f"solver.method=\"{args.solver}\"",
                                         "fracture.domains=[[4, 6], [4, 8], [4, 10]]"])
    # warm the Numba caches on a tiny scene so that neither timing includes compilation
    with tempfile.TemporaryDirectory() as d:
        for sym in (True, False):
            one(load_scene_text(DEMO_SCENE, ["discretization.spacing=0.1"]), sym, args.fields, d)
    ratios = []
    for rnd in range(args.repeat):
        rows = []
        print(f"round {rnd + 1}: load average {os.getloadavg()[0]:.2f}", flush=True)
        for sym in (True, False):
            with tempfile.TemporaryDirectory() as d:
                res, wall, cpu, st = one(scene, sym, args.fields, d)
            k1 = res.fracture[0]["K1"] if res.fracture else []
            rows.append((wall, cpu, k1))
            print(f"  symmetry={'on ' if sym else 'off'} points solved {res.solve_grid.n_real:>7,} DOFs {res.dofs:>8,} "
                  f"end-to-end {wall:7.2f} s (cpu {cpu:7.2f} s)  "
                  + ", ".join(f"{k} {v:.2f}" for k, v in st.items())
                  + f"  [discretize: {', '.join(f'{k[11:]} {v:.2f}' for k, v in res.timings.items() if k.startswith('discretize_'))}]"
                  f"  {', '.join(f'{b.result.method} {b.result.iterations} its' for b in res.blocks.values())}"
                  f"  K1 {['%.6g' % v for v in k1]}  converged {res.converged}  peak {peak_memory_mb():.0f} MB",
                  flush=True)
        (w_on, c_on, k_on), (w_off, c_off, k_off) = rows
        ratios.append((w_off / w_on, c_off / c_on))
        print(f"  speed-up (whole / quarter, end to end): wall {w_off / w_on:.2f}x, cpu {c_off / c_on:.2f}x", flush=True)
        if k_on and k_off:
            dk = max(abs(a - b) / abs(b) for a, b in zip(k_on, k_off))
            print(f"  max relative K1 difference quarter vs whole: {dk:.2e}", flush=True)
    print("ratios (wall, cpu): " + "; ".join(f"{w:.2f}x, {c:.2f}x" for w, c in ratios)
          + f"; load average now {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
