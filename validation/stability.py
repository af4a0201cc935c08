"""Stability study: method x thickness-to-spacing ratio -> converged?, iterations, time, K1 error.

The seed's central crack on one grid, quarter plate, h/dx from 20 to 0.05 and one near-cut ligament (2a/W = 0.95),
each solved by every method (pardiso, superlu, amg:pd-sa, amg:pyamg-sa, adr capped by wall time) on the same
assembled system; K1 (domain 4-10) against the first method's. Setup, figures and whether that K1 is right
(``validation/thin_plates.py``): docs/stability.md. Prints a Markdown table, a row per run as it is done.

    python -m validation.stability [--n 80] [--adr-seconds 60] [--rtol 1e-8] [--workers N | --scheduler ADDR]

The cases are independent tasks (:func:`pd_implicit.study.run_tasks`), here or on Dask workers; the methods of one
case run one after the other on one worker, so their times compare.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from pd_implicit.errors import SolverError
from pd_implicit.linalg.direct import pardiso_available
from pd_implicit.study import add_dask_arguments, run_tasks
from validation.speed_accuracy import k1_of, run_method, system as quarter_system


def one_case(n: int, h: float, ratio: float, methods, rtol: float, adr_seconds: float):
    base = quarter_system(2.0 / n, h, ratio)
    rows = []
    for method in methods:
        t = time.perf_counter()
        try:
            r, wall, system = run_method(base, method, rtol, adr_seconds, max_iterations=1000)
        except SolverError as exc:
            rows.append((method, False, 0, time.perf_counter() - t, float("nan"), None, str(exc)))
            continue
        rows.append((method, r.converged, r.iterations, wall, r.relative_residual, k1_of(system, r), "; ".join(r.notes)))
    return base.model.grid.n_real * 3, rows


def _case_task(task):
    n, label, h, ratio, methods, rtol, adr_seconds = task
    return label, h, one_case(n, h, ratio, methods, rtol, adr_seconds)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=80, help="points per side of the whole plate")
    ap.add_argument("--adr-seconds", type=float, default=60.0)
    ap.add_argument("--rtol", type=float, default=1e-8)
    ap.add_argument("--methods", nargs="+", default=None,
                    help="subset of pardiso superlu amg:pd-sa amg:pyamg-sa adr (default: all available)")
    ap.add_argument("--ratios", type=float, nargs="+", default=[20, 5, 1, 0.5, 0.2, 0.1, 0.05], help="h/dx values")
    add_dask_arguments(ap, "the cases")
    args = ap.parse_args(argv)
    methods = (["pardiso"] if pardiso_available() else []) + ["superlu", "amg:pd-sa", "amg:pyamg-sa", "adr"]
    methods = [m for m in methods if args.methods is None or m in args.methods]   # the first: K1 reference
    dx = 2.0 / args.n
    where = (f", on {args.workers} Dask workers (times per worker)" if args.workers else
             f", on the Dask cluster at {args.scheduler}" if args.scheduler else "")
    print(f"grid {args.n} x {args.n} (dx = {dx:g} mm), quarter plate, rtol {args.rtol:g}, ADR capped at "
          f"{args.adr_seconds:g} s{where}\n")
    print(f"| case | h/dx | DOFs | method | converged | iterations | time s | rel. residual | K1 | K1 vs {methods[0]} |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    cases = [("2a/W = 0.3", r * dx, 0.3) for r in args.ratios] + [("2a/W = 0.95 (near-cut ligament)", 20 * dx, 0.95)]
    tasks = [(args.n, label, h, ratio, methods, args.rtol, args.adr_seconds) for label, h, ratio in cases]
    for _, (label, h, (dofs, rows)) in run_tasks(_case_task, tasks, workers=args.workers, scheduler=args.scheduler):
        ref = rows[0][5]
        for method, ok, its, wall, rr, k1, notes in rows:
            err = abs(k1 / ref - 1) if (k1 is not None and ref not in (None, 0) and np.isfinite(k1)) else float("nan")
            k1s = f"{k1:.6g}" if k1 is not None and np.isfinite(k1) else "-"
            print(f"| {label} | {h / dx:g} | {dofs:,} | {method} | {'yes' if ok else 'NO'} | {its:,} | {wall:.2f} | "
                  f"{rr:.1e} | {k1s} | {err:.1e} |", flush=True)


if __name__ == "__main__":
    main()
