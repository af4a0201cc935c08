"""Benchmark assembly and solve of the out-of-plane block on the seed's 2 mm plate."""
from __future__ import annotations

import gc
import os
import platform
import time

import numpy as np

from ..scene import load_scene_text
from ..scenes import central_crack

def SCENE_TEXT(h: float, dx: float) -> str:
    """The benchmark scene: the seed's central crack (2a/W = 0.3) under pressure, whole plate."""
    return central_crack(spacing=dx, thickness=h)


def _side(text: str) -> int:
    import argparse

    n = int(text) if text.isdigit() else 0
    if n < 8 or n % 2:
        raise argparse.ArgumentTypeError(f"points per side must be an even whole number >= 8, got {text!r}")
    return n


def add_args(p):
    p.add_argument("--grids", type=_side, nargs="+", default=[80, 160, 320], help="points per side")
    p.add_argument("--thickness", type=float, default=0.5)
    p.add_argument("--solver", default="amg", choices=["none", "direct", "amg", "auto"],
                   help="solve after assembling ('none' to time assembly only)")
    p.add_argument("--rtol", type=float, default=1e-8)
    p.add_argument("--engine", default="auto", choices=["auto", "pd-sa", "pyamg-sa"], help="AMG engine")


def _rss_mb() -> float:
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmHWM"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


def run(args) -> int:
    from ..correction import surface_factors
    from ..discretization import build_grid
    from ..loads import load_vector, near_nullspace
    from ..material import PDConstants
    from ..operator import assemble
    from ..solvers import solve

    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"python {platform.python_version()}, numpy {np.__version__}")
    # warm up the kernels (compile / load cache) on a tiny grid so timings exclude JIT
    tiny = load_scene_text(SCENE_TEXT(args.thickness, 0.25))
    g = build_grid(tiny)
    fac, mu, _ = surface_factors(g)
    assemble(g, PDConstants.of(1e6, 0.3, args.thickness, g.delta), fac, mu, "out_of_plane")
    print(f"{'grid':>8} {'points':>9} {'DOFs':>9} {'nnz':>11} {'discretize s':>13} {'assemble s':>11} "
          f"{'solve s':>8} {'iters':>6} {'rel.res':>9} {'peak MB':>8}  (peak: process high-water mark so far)")
    for n in args.grids:
        gc.collect()
        scene = load_scene_text(SCENE_TEXT(args.thickness, 2.0 / n))
        t = time.perf_counter()
        g = build_grid(scene)
        fac, mu, _ = surface_factors(g)
        t_disc = time.perf_counter() - t
        t = time.perf_counter()
        consts = PDConstants.of(1e6, 0.3, args.thickness, g.delta)
        K = assemble(g, consts, fac, mu, "out_of_plane")
        t_asm = time.perf_counter() - t
        t_sol, its, rr = float("nan"), 0, float("nan")
        if args.solver != "none":
            f = load_vector(scene, g, "out_of_plane")
            t = time.perf_counter()
            # the same setup as the pipeline: SA on the bond-only operator, rigid + Kirchhoff modes, K u
            # matrix-free for CG and the finest level (both built lazily, inside the timing)
            from ..forces import MatrixFreeOperator

            r = solve(K, f, args.solver, args.rtol, B=near_nullspace(g, "out_of_plane"), blocksize=3,
                      precond_operator=lambda: assemble(g, consts, fac, mu, "out_of_plane", dilatation=False),
                      operator=lambda: MatrixFreeOperator(g, consts, fac, mu, "out_of_plane"),
                      h_over_dx=args.thickness / g.dx, thin=args.thickness < g.dx, engine=args.engine)
            t_sol, its, rr = time.perf_counter() - t, r.iterations, r.relative_residual
        print(f"{n:>4}x{n:<3} {g.n_real:>9,} {K.shape[0]:>9,} {K.nnz:>11,} {t_disc:>13.2f} {t_asm:>11.2f} "
              f"{t_sol:>8.2f} {its:>6} {rr:>9.1e} {_rss_mb():>8.0f}", flush=True)
        del K
    return 0
