"""The demo's first run (issue 30): ``pd-implicit demo`` from an empty kernel cache in a fresh venv, then warm.

Builds a venv (``--venv``, reused with ``--reuse``), installs the package into it from a copy of ``--source``
(default: this checkout; not editable, as a user installs it), then ``--repeats`` times: an empty
``NUMBA_CACHE_DIR`` (and ``PD_IMPLICIT_CACHE_DIR``, the free-edge profiles' user cache), one cold run and one
warm run on that cache.  Prints each run's wall time and CPU time (user + sys of the run and every process it
started), the load average around it, and the medians; checks that the cold run prints "compiling kernels (first
run only)" and the warm run does not, and that every run wrote the same SUMMARY.json (timings and memory aside)
and the same RESULT.npz, bit for bit (``--compare DIR`` also against another benchmark's outputs).

On a shared machine the CPU time is the stable figure of the compile work; the wall time is what a user waits.

    python validation/bench_first_run.py                     # this checkout, new venv, 3 repeats
    python validation/bench_first_run.py --reuse --serial    # also PD_IMPLICIT_PARALLEL_COMPILE=0 (one process)
    python validation/bench_first_run.py --source /tmp/base --venv /tmp/base-venv --keep /tmp/base-out
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LINE = "compiling kernels (first run only)"


def build_venv(venv: str, source: str, reuse: bool) -> str:
    exe = os.path.join(venv, "bin", "pd-implicit")
    if reuse and os.path.exists(exe):
        return exe
    shutil.rmtree(venv, ignore_errors=True)
    subprocess.run([sys.executable, "-m", "venv", venv], check=True)
    with tempfile.TemporaryDirectory() as tmp:     # a copy: pip builds in the source tree
        src = os.path.join(tmp, "src")
        shutil.copytree(source, src, ignore=shutil.ignore_patterns(".git", "__pycache__", "build", "*.egg-info",
                                                                   "results", "docs", "tests"))
        t = time.perf_counter()
        subprocess.run([os.path.join(venv, "bin", "pip"), "install", "-q", src], check=True,
                       stderr=subprocess.DEVNULL)
        print(f"venv {venv}: installed {source} in {time.perf_counter() - t:.0f} s", flush=True)
    return exe


def load() -> str:
    return "/".join(f"{x:.1f}" for x in os.getloadavg())


def timed(cmd, env) -> tuple[float, float, str, str]:
    """Wall and CPU seconds (user + sys, the process and its descendants) of ``cmd``; its stderr."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    out = subprocess.run(cmd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if out.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({out.returncode}):\n{out.stderr[-3000:]}")
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return wall, cpu, out.stderr, out.stdout


def stripped(path: str) -> dict:
    with open(path) as fh:
        d = json.load(fh)

    def strip(x):
        if isinstance(x, dict):
            return {k: strip(v) for k, v in x.items() if k not in ("timings_s", "peak_memory_mb")}
        return [strip(v) for v in x] if isinstance(x, list) else x

    return strip(d)


def same_npz(a: str, b: str) -> bool:
    import numpy as np

    with np.load(a) as x, np.load(b) as y:
        return sorted(x.files) == sorted(y.files) and all(np.array_equal(x[k], y[k]) for k in x.files)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--source", default=ROOT, help="the package source to install (default: this checkout)")
    ap.add_argument("--venv", default=os.path.join(tempfile.gettempdir(), "pd-first-run-venv"))
    ap.add_argument("--reuse", action="store_true", help="reuse --venv when it has pd-implicit")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--serial", action="store_true",
                    help="also measure the one-process compile (PD_IMPLICIT_PARALLEL_COMPILE=0)")
    ap.add_argument("--keep", metavar="DIR", help="keep the outputs (SUMMARY.json, RESULT.npz) in DIR")
    ap.add_argument("--compare", metavar="DIR", help="compare the outputs with a --keep DIR of another run")
    args = ap.parse_args(argv)

    exe = build_venv(args.venv, args.source, args.reuse)
    out_dir = args.keep or tempfile.mkdtemp(prefix="pd-first-run-")
    os.makedirs(out_dir, exist_ok=True)
    base_env = {k: v for k, v in os.environ.items()
                if k not in ("PYTHONPATH", "NUMBA_CACHE_DIR", "PD_IMPLICIT_CACHE_DIR", "PYTHONDONTWRITEBYTECODE")}
    print(f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {os.cpu_count()} cores, "
          f"python {sys.version.split()[0]}", flush=True)
    modes = [("parallel", "1")] + ([("serial", "0")] if args.serial else [])
    figures = {}
    outputs = []
    for label, switch in modes:
        for r in range(args.repeats):
            cache = tempfile.mkdtemp(prefix="pd-numba-cache-")
            env = dict(base_env, NUMBA_CACHE_DIR=cache, PD_IMPLICIT_CACHE_DIR=cache,
                       PD_IMPLICIT_PARALLEL_COMPILE=switch)
            for kind in ("cold", "warm"):
                stem = os.path.join(out_dir, f"{label}{r}_{kind}")
                before = load()
                wall, cpu, err, _ = timed([exe, "demo", "--out", stem + ".npz", "--json", stem + ".json"], env)
                if (LINE in err) != (kind == "cold"):
                    raise SystemExit(f"{kind} run: the first-run line is {'missing' if kind == 'cold' else 'there'}")
                figures.setdefault((label, kind), []).append((wall, cpu))
                outputs.append(stem)
                print(f"{label:8s} {kind} {r + 1}: wall {wall:6.2f} s  cpu {cpu:6.2f} s   load {before} -> {load()}",
                      flush=True)
            shutil.rmtree(cache, ignore_errors=True)
    print("medians of", args.repeats)
    for (label, kind), xs in figures.items():
        print(f"  {label:8s} {kind}: wall {statistics.median(w for w, _ in xs):6.2f} s   "
              f"cpu {statistics.median(c for _, c in xs):6.2f} s")
    ref = outputs[0]
    same = all(stripped(s + ".json") == stripped(ref + ".json") and same_npz(s + ".npz", ref + ".npz")
               for s in outputs[1:])
    print(f"every run's SUMMARY.json and RESULT.npz identical: {same}")
    if args.compare:
        other = os.path.join(args.compare, "parallel0_cold")
        match = stripped(other + ".json") == stripped(ref + ".json") and same_npz(other + ".npz", ref + ".npz")
        print(f"identical to {args.compare}: {match}")
        same = same and match
    return 0 if same else 1


if __name__ == "__main__":
    raise SystemExit(main())
