"""ADR against the implicit path on the seed's central-crack scene, at equal accuracy.

Scene, method and figures: docs/adr.md (``validation/adr_vs_implicit.py``). Per case (--grids x --ratios, W/2h):
the implicit reference at rtol 1e-8 (``pipeline.run``, method --implicit); ADR (``pd_implicit.linalg.adr.solve_adr``,
matrix-free) with snapshots of u every half decade of residual, the first within 0.1% in K1 and max |w| being "equal
accuracy"; the implicit path solved at each tolerance of the same ladder, loosest first, by the same rule. ADR stops
at --adr-seconds of wall time and then reports a step count extrapolated from the last decade's rate, labelled so.
Times are the solve only (the assembly of K listed separately).  Usage::

    python3 validation/adr_vs_implicit.py --grids 80 160 --ratios 2 6 10 50 [--threads 1]
    python3 validation/adr_vs_implicit.py --matvec --grids 80 160 320   # K u: matrix-free vs CSR product

Results are printed as a table and appended to validation/results/adr_vs_implicit.jsonl.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import time

import numba
import numpy as np

from pd_implicit.core.system import block_system, discretize
from pd_implicit.gallery import central_crack
from pd_implicit.linalg.adr import solve_adr
from pd_implicit.pipeline import run
from pd_implicit.post.fracture import fracture_parameters
from pd_implicit.scene import load_scene_text
from pd_implicit.study import machine_line, timed

HERE = os.path.dirname(os.path.abspath(__file__))
SNAPSHOTS = [10.0 ** (-k / 2) for k in range(2, 17)]   # 1e-1 ... 1e-8


def scene(h: float, n: int, rtol: float = 1e-8):
    """The seed's central crack (2a/W = 0.3) under pressure on n x n points, ``rtol`` as the scene file spells it
    (6 significant digits)."""
    return load_scene_text(central_crack(spacing=2.0 / n, thickness=h, rtol=float(f"{rtol:.6g}")))


def k1_of(result_like, u_block):
    u = np.zeros_like(result_like.u)
    u[:, 2:5] = u_block.reshape(-1, 3)
    fr = fracture_parameters(dataclasses.replace(result_like, u=u))
    return fr[0]["K1_mean"], float(np.max(np.abs(u[:, 2])))


def one_case(n, ratio, implicit, adr_seconds, acc, engines=("auto",)):
    h = 2.0 / (2.0 * ratio)
    sc0 = scene(h, n)

    def versus(K1, w):
        """K1 and max |w| with their relative differences from the reference (the first implicit run's)."""
        return {"K1": K1, "w_max": w, "dK1": abs(K1 - K1_ref) / abs(K1_ref), "dw": abs(w - w_ref) / w_ref}

    def implicit_row(r_e, label_suffix, **extra):
        b_e = r_e.blocks["out_of_plane"]
        label = b_e.result.method + (f" {b_e.result.backend}" if b_e.result.backend else "")
        return {"grid": n, "ratio": ratio, "h": h, "dofs": b_e.K.shape[0], "method": f"{label} ({label_suffix})",
                "converged": b_e.result.converged, "iterations": b_e.result.iterations,
                "seconds": r_e.timings["solve"], "assemble_s": r_e.timings["assemble"],
                "residual": b_e.result.relative_residual,
                **versus(r_e.fracture[0]["K1_mean"], float(np.max(np.abs(r_e.u[:, 2])))), **extra}

    rows = []
    for engine in engines:          # the first run is the reference
        r_e = run(sc0, method=implicit, symmetry=False, amg_engine=engine)   # the whole plate, as in the seed
        if not rows:
            r_i, blk = r_e, r_e.blocks["out_of_plane"]
            K1_ref, w_ref = r_i.fracture[0]["K1_mean"], float(np.max(np.abs(r_i.u[:, 2])))
        rows.append(implicit_row(r_e, "rtol 1e-8"))
    if implicit != "direct":
        # the implicit path at equal accuracy, by the same rule as ADR: the loosest tolerance of the same
        # half-decade ladder (each a separate solve, setup included) whose K1 and max |w| are within acc
        for engine in engines:
            for thr in SNAPSHOTS:
                r_e = run(scene(h, n, thr), method=implicit, symmetry=False, amg_engine=engine)
                if r_e.blocks["out_of_plane"].result.method == "direct":
                    break                  # auto chose a direct solve: a tolerance ladder means nothing
                row = implicit_row(r_e, f"K1 to {acc:.1%}", rtol=thr,
                                   # the loosest rung already meeting the rule: the time is an upper bound
                                   upper_bound=thr == SNAPSHOTS[0])
                if row["dK1"] <= acc and row["dw"] <= acc:
                    rows.append(row)
                    break
    assert r_i.solve_grid.n_real == r_i.grid.n_real    # the whole plate
    op, t_op, _ = timed(lambda: dataclasses.replace(blk.system).operator())   # the scene's material, afresh
    res = solve_adr(blk.K, blk.f, 1e-8, operator=op, snapshots=SNAPSHOTS, time_limit=adr_seconds,
                    progress=False)
    steps_s = res.seconds / max(res.iterations, 1)
    hit = None
    for thr, it, sec, u in res.adr_info["snapshots"]:
        v = versus(*k1_of(r_i, u))
        if hit is None and v["dK1"] <= acc and v["dw"] <= acc:
            hit = {"threshold": thr, "iterations": it, "seconds": sec, **v}
    final = {"grid": n, "ratio": ratio, "h": h, "dofs": blk.K.shape[0], "method": "adr",
             "converged": res.converged, "iterations": res.iterations, "seconds": res.seconds,
             "setup_s": t_op, "ms_per_step": 1e3 * steps_s, "residual": res.relative_residual,
             **versus(*k1_of(r_i, res.u)), "error_estimate": res.adr_info.get("error_estimate"),
             "omega_min2": res.adr_info.get("omega_min2"), "notes": res.notes}
    if not res.converged:
        hist = np.asarray(res.residual_history)
        m = len(hist)
        k0 = max(0, m - max(m // 10, 50))
        rate = (math.log(hist[-1]) - math.log(hist[k0])) / max(m - 1 - k0, 1)
        if rate < 0:
            final["extrapolated_steps_to_rtol"] = int(m + math.log(1e-8 / hist[-1]) / rate)
            final["extrapolated_seconds_to_rtol"] = final["extrapolated_steps_to_rtol"] * steps_s
    rows.append(dict(final, method="adr (rtol 1e-8)"))
    if hit is not None:
        rows.append(dict(final, method=f"adr (K1 to {acc:.1%})", converged=True, iterations=hit["iterations"],
                         seconds=hit["seconds"], residual=hit["threshold"],
                         **{k: hit[k] for k in ("K1", "w_max", "dK1", "dw")}))
    else:
        rows.append(dict(final, method=f"adr (K1 to {acc:.1%})", converged=False,
                         note="not reached within the run"))
    return rows


def matvec_bench(grids, repeats=20):
    """Time one internal-force evaluation: CSR product K @ u against the matrix-free kernel, per thread
    count (1 and numba's default), in the same run."""
    nthreads = numba.get_num_threads()
    print(f"{'grid':>7} {'DOFs':>8} {'nnz(K)':>11} {'K MB':>7} {'K@u ms':>8} "
          + " ".join(f"{'mf ms t=' + str(t):>10}" for t in sorted({1, nthreads})) + "  max rel diff")
    for n in grids:
        system = block_system(discretize(scene(0.5, n), symmetry=False), "out_of_plane")   # the whole plate
        K, op = system.K, system.operator()
        u = np.random.default_rng(0).standard_normal(K.shape[0])
        ref = K @ u
        t = time.perf_counter()
        for _ in range(repeats):
            K @ u
        tk = (time.perf_counter() - t) / repeats
        out = np.empty_like(u)
        tm = []
        for th in sorted({1, nthreads}):
            numba.set_num_threads(th)
            op.matvec(u, out=out)
            t = time.perf_counter()
            for _ in range(repeats):
                op.matvec(u, out=out)
            tm.append((time.perf_counter() - t) / repeats)
        numba.set_num_threads(nthreads)
        mb = (K.data.nbytes + K.indices.nbytes + K.indptr.nbytes) / 1e6
        err = np.linalg.norm(out - ref) / np.linalg.norm(ref)
        print(f"{n:>5d}^2 {K.shape[0]:>8,d} {K.nnz:>11,d} {mb:>7.0f} {1e3 * tk:>8.2f} "
              + " ".join(f"{1e3 * x:>10.2f}" for x in tm) + f"  {err:.1e}", flush=True)
        del K, op, system


def fmt(r):
    conv = "" if r.get("converged", True) else " (stopped)"
    return (f"{r['grid']:>5d}^2 {r['ratio']:>5g} {r['method']:>28s} {r['iterations']:>9,d} {r['seconds']:>9.2f} "
            f"{r['residual']:>9.1e} {r['K1']:>11.5e} {r['dK1']:>9.1e} {r['w_max']:>11.5e} {r['dw']:>9.1e}{conv}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grids", type=int, nargs="+", default=[80, 160])
    ap.add_argument("--ratios", type=float, nargs="+", default=[2, 6, 10, 50])
    ap.add_argument("--implicit", default="auto", choices=["auto", "amg", "direct"])
    ap.add_argument("--engines", nargs="+", default=["auto"], choices=["auto", "pd-sa", "pyamg-sa"],
                    help="AMG engines to time (the first one's K1 is the reference)")
    ap.add_argument("--adr-seconds", type=float, default=900.0, help="wall-time cap of one ADR run")
    ap.add_argument("--accuracy", type=float, default=1e-3, help="relative K1 agreement that counts as equal")
    ap.add_argument("--threads", type=int, default=None, help="numba threads (default: numba's)")
    ap.add_argument("--matvec", action="store_true", help="only time K u (matrix-free vs CSR)")
    ap.add_argument("--out", default=os.path.join(HERE, "results", "adr_vs_implicit.jsonl"))
    args = ap.parse_args(argv)
    if args.threads:
        numba.set_num_threads(args.threads)
    print(f"{machine_line()}; numba threads {numba.get_num_threads()} (timings are noisy, compare ratios)")
    print(f"{'grid':>7} {'W/2h':>5} {'method':>28} {'iters':>9} {'time s':>9} {'resid':>9} {'K1':>11} "
          f"{'dK1':>9} {'w_max':>11} {'dw':>9}", flush=True)
    if args.matvec:
        matvec_bench(args.grids)
        return
    # warm-up: compile every kernel on a tiny grid so no timing includes JIT
    one_case(20, 2, args.implicit, 30, args.accuracy, args.engines)
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    for n in args.grids:
        for ratio in args.ratios:
            rows = one_case(n, ratio, args.implicit, args.adr_seconds, args.accuracy, args.engines)
            for r in rows:
                print(fmt(r), flush=True)
            imp = [r for r in rows if not r["method"].startswith("adr")]
            a = rows[len(imp)]
            extra = ""
            if "extrapolated_steps_to_rtol" in a:
                extra = (f"  [extrapolated, not measured: ~{a['extrapolated_steps_to_rtol']:,} steps, "
                         f"~{a['extrapolated_seconds_to_rtol']:.0f} s to rtol 1e-8]")
            eq = rows[len(imp) + 1]
            print(f"        ADR {a['ms_per_step']:.2f} ms/step; error estimate {a['error_estimate']:.1e}{extra}")
            for r in imp:
                ratio_t = eq["seconds"] / r["seconds"] if eq.get("converged") and r["seconds"] > 0 else None
                bound = (f" (met at the loosest tolerance tried, rtol {r['rtol']:g}: the implicit time is an upper "
                         "bound, the ratio a lower one)") if r.get("upper_bound") else ""
                print(f"        time ratio ADR/implicit at equal accuracy, {r['method']}: "
                      f"{'n/a' if ratio_t is None else f'{ratio_t:.1f}x'}{bound}", flush=True)
            with open(args.out, "a") as fh:
                for r in rows:
                    fh.write(json.dumps(dict(r, load_average=os.getloadavg()[0],
                                             threads=numba.get_num_threads()), default=str) + "\n")


if __name__ == "__main__":
    main()
