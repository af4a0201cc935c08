"""Direct backends against AMG on the same assembled out-of-plane systems, in one run.

The seed's central crack, whole plate, thick (h = 0.5 mm) and thin (h = dx/2): superlu (skipped above
``--superlu-max`` DOFs), pardiso (``pd-implicit[fast]``) and amg (its bond-only assembly included) solve the same
K u = f to rtol; memory: PARDISO's report, SuperLU's nnz(L + U) x 12 B, AMG's hierarchy and the matrix-free operator's arrays.
Figures: docs/performance.md ("Direct backends against AMG, one run"). Prints a Markdown table, a row per solve.

    python -m validation.bench_direct [--grids 80 160 320] [--superlu-max 20000] [--rtol 1e-8]
"""
from __future__ import annotations

import argparse

from pd_implicit.linalg.direct import pardiso_available
from pd_implicit.study import machine_line
from validation.speed_accuracy import run_method, system as seed_system


METHODS = ("superlu", "pardiso", "amg")


def one(n: int, h: float, rtol: float, superlu_max: int, maxiter: int, methods=METHODS):
    base = seed_system(2.0 / n, h, symmetry=False)   # the whole plate
    dofs, rows = base.f.shape[0], []
    methods = [m for m in methods if (m != "pardiso" or pardiso_available())
               and (m != "superlu" or dofs <= superlu_max)]
    for m in methods:    # each on a copy of base (a direct one assembles K, outside its r.seconds)
        r, wall, system = run_method(base, m, rtol, 0, max_iterations=maxiter)
        if m == "amg":       # as in the pipeline: the bond-only assembly, the matrix-free operator, AMG setup + CG
            op = system.operator()
            dt, mem = wall, r.precond_bytes + getattr(op, "op", op).memory_bytes   # the hierarchy, the operator
        else:
            dt, mem = r.seconds, r.factor_bytes      # analysis + factorization + solve (+ refinement)
        rows.append((m, dt, r.iterations, r.relative_residual, r.converged, mem))
    return dofs, rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grids", type=int, nargs="+", default=[80, 160, 320])
    ap.add_argument("--superlu-max", type=int, default=20_000)
    ap.add_argument("--rtol", type=float, default=1e-8)
    ap.add_argument("--maxiter", type=int, default=300, help="CG iteration cap")
    ap.add_argument("--thick-only", action="store_true", help="skip the thin plate (h = dx/2)")
    ap.add_argument("--thin-only", action="store_true", help="skip the thick plate (h = 0.5)")
    ap.add_argument("--methods", nargs="+", choices=METHODS, default=list(METHODS))
    args = ap.parse_args(argv)
    print(machine_line())
    print("| grid | h/dx | DOFs | method | time s | iterations | rel. residual | converged | memory MB | vs fastest |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    one(16, 0.5, args.rtol, args.superlu_max, args.maxiter)   # warm-up: Numba kernels, MKL loaded, PyAMG imported
    for n in args.grids:
        for h in (0.5,) if args.thick_only else (0.5 * 2.0 / n,) if args.thin_only else (0.5, 0.5 * 2.0 / n):
            dofs, rows = one(n, h, args.rtol, args.superlu_max, args.maxiter, args.methods)
            best = min(r[1] for r in rows if r[4]) if any(r[4] for r in rows) else float("nan")
            for m, dt, its, rr, conv, mem in rows:
                print(f"| {n} x {n} | {h * n / 2.0:g} | {dofs:,} | {m} | {dt:.2f} | {its} | {rr:.1e} | "
                      f"{'yes' if conv else '**no**'} | {mem / 2**20:,.0f} | {dt / best:.2f} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
