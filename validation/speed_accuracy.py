"""Speed against accuracy: F1 error against solve time for direct (PARDISO, SuperLU), AMG and ADR (issue 5).

The seed's central crack (2a/W = 0.3), quarter plate, per W/2h and spacing every method at several tolerances;
F1 errors against Ref. [12] (``REF12``) and the finest implicit result (spacing 0.00625, AMG, rtol 1e-9). Setup
and figures: docs/performance.md, "Speed against accuracy". Writes ``docs/figures/speed_accuracy.png`` and
``validation/results/speed_accuracy.md``.

    python -m validation.speed_accuracy [--adr-seconds 60] [--workers N | --scheduler ADDRESS]

The finest references and the grids are independent tasks (:func:`pd_implicit.study.run_tasks`), here or on Dask
workers; the methods of one grid run one after the other on one worker, so their times compare.
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import os
import time

from pd_implicit.core.system import block_system, discretize
from pd_implicit.gallery import central_crack
from pd_implicit.io.figures import pyplot, save
from pd_implicit.linalg.direct import pardiso_available
from pd_implicit.linalg.options import SolveOptions
from pd_implicit.linalg.solve import solve
from pd_implicit.pipeline import BlockSolution, make_result
from pd_implicit.post.fracture import fracture_parameters
from pd_implicit.scene import load_scene_text
from pd_implicit.study import add_dask_arguments, run_tasks

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
REF12 = {2: 0.426}   # seed Table 1, 2a/W = 0.3 (Ref. [12], Sosa & Eischen 1986)
A = 0.3              # half crack length (2a/W = 0.3, W = 2)


def system(dx, h, crack_ratio=0.3, symmetry=True):
    """The quarter plate's out-of-plane system (the pipeline's builder, the scene's material; also stability.py,
    and with ``symmetry=False`` the whole plate's, bench_direct.py)."""
    scene = load_scene_text(central_crack(spacing=dx, thickness=h, crack_ratio=crack_ratio, domains=[(4, 10)]))
    return block_system(discretize(scene, symmetry=symmetry), "out_of_plane")


def k1_of(s, res):
    """K1 (domain 4-10) at the tip (a, 0) of the solution ``res`` of the system ``s``; NaN without a tip."""
    tips = fracture_parameters(make_result(s.model, {"out_of_plane": BlockSolution(s, res)}))
    return max(tips, key=lambda tp: tp["tip"][0])["K1"][0] if tips else float("nan")


def f1_of(s, res):
    return k1_of(s, res) / (1.0 * 1.0 * math.sqrt(A))


def run_method(s, method, rtol, adr_seconds, **amg_options):
    """Solve a copy of ``s`` by ``method`` (adr, pardiso, superlu, amg or amg:<engine>; shared with stability.py
    and bench_direct.py); AMG as in the pipeline: its operators built inside the timing. (result, wall s, copy)."""
    s = dataclasses.replace(s)
    t = time.perf_counter()
    if method == "adr":
        r = solve(s, "adr", SolveOptions(rtol=rtol, adr_progress=False, adr_time_limit=adr_seconds))
    elif method in ("pardiso", "superlu"):
        r = solve(s, "direct", SolveOptions(rtol=rtol, direct_backend=method))
    else:
        engine = {"amg_engine": method.split(":")[1]} if ":" in method else {}
        r = solve(s, "amg", SolveOptions(rtol=rtol, **engine, **amg_options))
    return r, time.perf_counter() - t, s


def _task(task):
    """One independent unit: the finest reference of a W/2h (dx None), or every method on one grid."""
    ratio, dx, adr_seconds = task
    h = 2.0 / (2 * ratio)
    if dx is None:
        sf = system(0.00625, h)
        rf, _, _ = run_method(sf, "amg", 1e-9, 0)
        assert rf.converged, "the reference solve must converge"
        return f1_of(sf, rf)
    s = system(dx, h)
    plan = [("amg", r) for r in (1e-4, 1e-6, 1e-8)] + [("adr", r) for r in (1e-3, 1e-4, 1e-6)]
    if s.K.shape[0] <= 20_000:
        plan.insert(0, ("superlu", 1e-8))
    if pardiso_available():
        plan.insert(0, ("pardiso", 1e-8))
    out = []
    for method, rtol in plan:
        r, wall, _ = run_method(s, method, rtol, adr_seconds)
        out.append((method, rtol, r.converged, r.iterations, wall, f1_of(s, r)))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--adr-seconds", type=float, default=60.0)
    ap.add_argument("--spacings", type=float, nargs="+", default=[0.05, 0.025, 0.0125])
    ap.add_argument("--ratios", type=float, nargs="+", default=[2, 10], help="W/2h values")
    add_dask_arguments(ap, "the grids (times per worker: each has 1/N of the cores)")
    args = ap.parse_args(argv)
    tasks = [(ratio, dx, args.adr_seconds) for ratio in args.ratios for dx in [None] + list(args.spacings)]
    done = {}
    for i, value in run_tasks(_task, tasks, workers=args.workers, scheduler=args.scheduler):
        done[tasks[i][:2]] = value
        ratio, dx = tasks[i][:2]
        print(f"(W/2h = {ratio:g}: " + (f"finest implicit F1 = {value:.5f} at spacing 0.00625)" if dx is None else
                                        f"spacing {dx:g}: {len(value)} runs done)"), flush=True)
    rows = []
    lines = ["| W/2h | spacing | method | rtol | converged | iterations | solve s | F1 | err vs Ref[12] | "
             "err vs finest |", "|---|---|---|---|---|---|---|---|---|---|"]
    for ratio in args.ratios:
        f1_finest = done[(ratio, None)]
        for dx in args.spacings:
            for method, rtol, conv, its, wall, f1 in done[(ratio, dx)]:
                e12 = abs(f1 / REF12[ratio] - 1) if ratio in REF12 else float("nan")
                efin = abs(f1 / f1_finest - 1)
                rows.append((ratio, dx, method, rtol, conv, its, wall, f1, e12, efin))
                lines.append(f"| {ratio:g} | {dx:g} | {method} | {rtol:g} | {'yes' if conv else 'no'} | "
                             f"{its:,} | {wall:.3f} | {f1:.5f} | "
                             f"{'-' if math.isnan(e12) else f'{e12:.2%}'} | {efin:.2%} |")
    print("\n".join(lines), flush=True)
    os.makedirs(os.path.join(HERE, "results"), exist_ok=True)
    with open(os.path.join(HERE, "results", "speed_accuracy.md"), "w") as fh:
        fh.write("# Speed against accuracy (validation/speed_accuracy.py)\n\n" + "\n".join(lines) + "\n")
    plot(rows, os.path.join(ROOT, "docs", "figures", "speed_accuracy.png"))


def plot(rows, path):
    fig, axes = pyplot().subplots(1, 2, figsize=(11, 4.5), sharey=True)
    marker = {"pardiso": "D", "superlu": "s", "amg": "o", "adr": "^"}
    colors = {0.05: "tab:blue", 0.025: "tab:orange", 0.0125: "tab:green", 0.00625: "tab:red"}
    for ax, ratio in zip(axes, sorted({r[0] for r in rows})):
        for method in ("pardiso", "superlu", "amg", "adr"):
            for dx in sorted({r[1] for r in rows}, reverse=True):
                sel = [r for r in rows if r[0] == ratio and r[1] == dx and r[2] == method]
                if not sel:
                    continue
                ax.loglog([r[6] for r in sel], [max(r[9], 1e-7) for r in sel], marker[method] + "-",
                          color=colors.get(dx, "k"), mfc="none" if method == "adr" else None,
                          label=f"{method}, dx = {dx:g}")
        ax.set_title(f"W/2h = {ratio:g}: F1 error vs the finest implicit result")
        ax.set_xlabel("solve time [s] (2-core machine, quarter plate)")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("|F1 / F1(dx = 0.00625) - 1|")
    next((ax for ax in axes[::-1] if ax.lines), axes[-1]).legend(fontsize=7, ncol=2)
    save(fig, path)


if __name__ == "__main__":
    main()
