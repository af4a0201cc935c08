"""Benchmark assembly and solve of the out-of-plane block on the seed's 2 mm plate."""
from __future__ import annotations

import gc
import os
import platform
import time

import numpy as np

from ..gallery import central_crack
from ..scene import load_scene_text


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
    from ..core.system import block_system, discretize
    from ..linalg.options import SolveOptions
    from ..linalg.solve import solve

    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"python {platform.python_version()}, numpy {np.__version__}")
    # warm up the kernels (compile / load cache) on a tiny grid so timings exclude JIT
    block_system(discretize(load_scene_text(SCENE_TEXT(args.thickness, 0.25)), symmetry=False), "out_of_plane")
    options = SolveOptions(rtol=args.rtol, amg_engine=args.engine)
    print(f"{'grid':>8} {'points':>9} {'DOFs':>9} {'nnz':>11} {'discretize s':>13} {'assemble s':>11} "
          f"{'solve s':>8} {'iters':>6} {'rel.res':>9} {'peak MB':>8}  (peak: process high-water mark so far)")
    for n in args.grids:
        gc.collect()
        scene = load_scene_text(SCENE_TEXT(args.thickness, 2.0 / n))
        t = time.perf_counter()
        model = discretize(scene, symmetry=False)     # the whole plate
        t_disc = time.perf_counter() - t
        t = time.perf_counter()
        system = block_system(model, "out_of_plane")
        t_asm = time.perf_counter() - t
        t_sol, its, rr = float("nan"), 0, float("nan")
        if args.solver != "none":
            # the pipeline's solve: SA on the bond-only operator, rigid + Kirchhoff modes, K u matrix-free for
            # CG and the finest level (both built lazily, inside the timing)
            t = time.perf_counter()
            r = solve(system, args.solver, options)
            t_sol, its, rr = time.perf_counter() - t, r.iterations, r.relative_residual
        K = system.K
        print(f"{n:>4}x{n:<3} {model.grid.n_real:>9,} {K.shape[0]:>9,} {K.nnz:>11,} {t_disc:>13.2f} {t_asm:>11.2f} "
              f"{t_sol:>8.2f} {its:>6} {rr:>9.1e} {_rss_mb():>8.0f}", flush=True)
        del K, system
    return 0
