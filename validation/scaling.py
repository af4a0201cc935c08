"""Time and memory against the number of points (issue 17): the seed's central-crack plate (W = 2 mm,
h = 0.1 mm) solved end to end by ``pd-implicit solve`` in a fresh process per grid (pd-sa, matrix-free), whole
plate from 80 x 80 to 1000 x 1000, 2000 x 2000 quarter and whole (refused up front when it will not fit): wall
time and peak memory per point. Figures: docs/performance.md, "A million points".

    python3 validation/scaling.py --sizes 80 160 320 640 1000 --csv validation/results/scaling.csv \
        --figure docs/figures/scaling.png

Per stage (issue 30), one grid in one process (docs/performance.md, "Memory a point")::

    python3 validation/scaling.py --stages 1000
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from pd_implicit.gallery import central_crack


def run_one(n: int, whole: bool, tmp: str) -> dict:
    scene = os.path.join(tmp, f"seed_{n}.toml")
    with open(scene, "w") as fh:
        fh.write(central_crack(spacing=2.0 / n, thickness=0.1, method="amg"))
    js = os.path.join(tmp, f"s_{n}_{int(whole)}.json")
    cmd = [sys.executable, "-m", "pd_implicit", "solve", scene, "--json", js, "-q"] + (["--no-symmetry"] if whole else [])
    t = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t
    row = dict(points_a_side=n, model="whole" if whole else "symmetry", exit=p.returncode, wall_s=round(wall, 2))
    if p.returncode == 0:
        s = json.load(open(js))
        row.update(points=s["points"], dofs=s["dofs"], nnz=s["nnz"], iterations=s["solver"]["iterations"],
                   peak_mb=round(s["peak_memory_mb"], 1), **{f"t_{k}": round(v, 2) for k, v in s["timings_s"].items()})
    else:
        row.update(points=n * n, message=p.stderr.strip().splitlines()[-1] if p.stderr.strip() else "")
    return row


#: the stages timed by :func:`stage_profile`: (module, function, label); those a version of the package does not
#: have are skipped (so that the same script profiles the code before a change)
STAGES = (("pd_implicit.core.system", "build_grid", "grid"),
          ("pd_implicit.core.system", "surface_factors", "surface correction"),
          ("pd_implicit.core.system", "assemble_bond_only_bsr", "bond-only operator (BSR)"),
          ("pd_implicit.core.system", "assemble", "assembly (CSR)"),             # the code before issue 30
          ("pd_implicit.core.system", "to_bsr_inplace", "CSR to BSR"),           # the code before issue 30
          ("pd_implicit.linalg.multigrid", "block_diag_inv", "block inverses"),
          ("pd_implicit.linalg.multigrid", "coarse_hierarchy", "hierarchy"),     # the code before issue 30
          ("pd_implicit.linalg.multigrid", "prolongator", "prolongator"),
          ("pd_implicit.linalg.multigrid", "galerkin", "Galerkin product"),
          ("pyamg", "smoothed_aggregation_solver", "PyAMG coarse levels"),
          ("pd_implicit.core.system", "MatrixFreeOperator", "matrix-free operator"),
          ("pd_implicit.linalg.multigrid", "lanczos_max_eig", "Lanczos estimate"),
          ("pd_implicit.linalg.multigrid", "pcg", "CG"))


def _rss_gb() -> float:
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 2**20
    return float("nan")


def stage_profile(n: int, whole: bool = True, dtype: str | None = None) -> dict:
    """Run the seed's plate of ``n x n`` points through ``pipeline.run`` in this process with the :data:`STAGES`
    wrapped: per call, wall and CPU seconds, resident memory at its start and end and the peak between."""
    import functools
    import importlib
    import resource
    import threading

    from pd_implicit import pipeline
    from pd_implicit.linalg.memory import peak_memory_mb
    from pd_implicit.scene import load_scene_text

    if dtype:                  # the bond-only operator's dtype (default: BlockSystem's, float32), set on each system
        make = pipeline.block_system

        def block_system(*a, **k):
            s = make(*a, **k)
            s.preconditioner_dtype = np.dtype(dtype).type
            return s

        pipeline.block_system = block_system
    t0 = time.perf_counter()
    samples: list = []
    done = threading.Event()

    def sample():
        while not done.is_set():
            samples.append((time.perf_counter() - t0, _rss_gb()))
            done.wait(0.05)

    threading.Thread(target=sample, daemon=True).start()
    events = []
    for modname, name, label in STAGES:
        mod = importlib.import_module(modname)
        f = getattr(mod, name, None)
        if f is None:
            continue

        def wrapped(*a, _f=f, _label=label, **k):
            w, c, r0 = time.perf_counter() - t0, time.process_time(), _rss_gb()
            try:
                return _f(*a, **k)
            finally:
                w1 = time.perf_counter() - t0
                peak = max([r for t, r in samples if w <= t <= w1] + [r0, _rss_gb()])
                events.append(dict(stage=_label, start_s=round(w, 2), wall_s=round(w1 - w, 2),
                                   cpu_s=round(time.process_time() - c, 2), rss_start_gb=round(r0, 3),
                                   rss_end_gb=round(_rss_gb(), 3), peak_gb=round(peak, 3)))

        setattr(mod, name, functools.wraps(f)(wrapped))
    scene = load_scene_text(central_crack(spacing=2.0 / n, thickness=0.1, method="amg"))
    cpu0 = time.process_time()
    res = pipeline.run(scene, symmetry=not whole)
    done.set()
    sol = res.blocks["out_of_plane"]
    sol = getattr(sol, "result", sol)
    k1 = [[float(v) for v in np.ravel(t.K1)] for t in (res.fracture or []) if hasattr(t, "K1")]
    return dict(points_a_side=n, model="whole" if whole else "symmetry", points=int(res.grid.n_real),
                iterations=getattr(sol, "iterations", None), relative_residual=getattr(sol, "relative_residual", None),
                K1=k1, timings_s={k: round(v, 2) for k, v in res.timings.items()},
                cpu_s=round(time.process_time() - cpu0, 1), peak_rss_gb=round(max(r for _, r in samples), 3),
                ru_maxrss_gb=round(peak_memory_mb() / 1024, 3),
                kb_per_point=round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / res.grid.n_real, 2),
                stages=events)


def print_stages(prof: dict) -> None:
    print(f"{prof['points_a_side']} x {prof['points_a_side']} ({prof['model']}, {prof['points']:,} points): "
          f"{prof['iterations']} CG iterations, relative residual {prof['relative_residual']:.3g}, "
          f"process peak {prof['ru_maxrss_gb']:.2f} GB ({prof['kb_per_point']:.2f} KB a point), CPU {prof['cpu_s']} s")
    print("timings_s", json.dumps(prof["timings_s"]))
    print("K1", prof["K1"])
    print(f"{'stage':28s} {'start s':>8s} {'wall s':>8s} {'cpu s':>8s} {'RSS GB':>15s} {'peak GB':>8s}")
    for e in sorted(prof["stages"], key=lambda e: e["start_s"]):
        print(f"{e['stage']:28s} {e['start_s']:8.2f} {e['wall_s']:8.2f} {e['cpu_s']:8.2f} "
              f"{e['rss_start_gb']:6.2f} -> {e['rss_end_gb']:5.2f} {e['peak_gb']:8.2f}")


def figure(rows, path):
    from pd_implicit.io.figures import pyplot, save   # here, not at the top: --stages also profiles older versions

    plt = pyplot()
    ok = [r for r in rows if r["exit"] == 0 and r["model"] == "whole"]
    n = [r["points"] for r in ok]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    for ax, key, scale, label in ((a1, "wall_s", 1e6, "wall time per million points (s)"),
                                  (a2, "peak_mb", 1e3, "peak memory per point (KB)")):
        per = [r[key] / r["points"] * scale for r in ok]
        ax.plot(n, per, "o-", label="pd-implicit solve (whole plate)")
        ax.axhline(per[-1], ls="--", color="0.5", label="ideal linear (constant per point, at the largest grid)")
        ax.set_xscale("log")
        ax.set_xlabel("plate points")
        ax.set_ylabel(label)
        ax.legend(fontsize=8)
    fig.suptitle("Seed plate, h = 0.1 mm, pd-sa (matrix-free K), 2 cores: cost per point against size")
    save(fig, path, dpi=110)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[80, 160, 320, 640, 1000])
    ap.add_argument("--big", type=int, default=2000, help="the size also run with symmetry and whole (0: skip)")
    ap.add_argument("--csv", default=None)
    ap.add_argument("--figure", default=None)
    ap.add_argument("--stages", type=int, default=None, metavar="N",
                    help="profile the stages of one N x N run in this process (whole plate unless --symmetry)")
    ap.add_argument("--symmetry", action="store_true", help="with --stages: the symmetry-reduced plate")
    ap.add_argument("--json", default=None, help="with --stages: write the profile here")
    ap.add_argument("--preconditioner-dtype", default=None, choices=("float32", "float64"),
                    help="with --stages: the bond-only operator's values (default: the package's)")
    args = ap.parse_args(argv)
    if args.stages:
        prof = stage_profile(args.stages, whole=not args.symmetry, dtype=args.preconditioner_dtype)
        print_stages(prof)
        if args.json:
            with open(args.json, "w") as fh:
                json.dump(prof, fh, indent=1)
        return 0
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        run_one(40, True, tmp)                       # compile / load the kernel cache once
        jobs = [(n, True) for n in args.sizes] + ([(args.big, False), (args.big, True)] if args.big else [])
        for n, whole in jobs:
            r = run_one(n, whole, tmp)
            rows.append(r)
            print(json.dumps(r), flush=True)
    if args.csv:
        from pd_implicit.study import write_csv

        write_csv(args.csv, rows)
    if args.figure:
        figure(rows, args.figure)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
