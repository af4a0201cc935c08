"""The first run's kernel compilation, split over the cores (issue 30).

From an empty Numba cache the demo spends nearly all of its time compiling kernels, one after another, on one
core.  :func:`compile_kernels` compiles the kernels a run needs *before* it starts, from the explicit
signatures of :mod:`pd_implicit.warmup_kernels`, on ``min(2, cores)`` processes: this process compiles one set,
a forked worker the other, each into the shared on-disk cache (``cache=True``); the run then starts, with this
process's set in memory and the worker's loaded from the cache.

The two sets are disjoint *call trees*: a kernel that calls another compiles the callee too (and writes its
cache), so every group of kernels linked by calls goes to one process (a union-find over the recorded nested
compiles), and no cache file is ever written by two processes.  The run does not start before the worker has
finished, so it never reads a half-written entry.  A signature that no longer matches the code (a kernel's
arguments changed) only costs time: the run then compiles that kernel itself, as before;
``tests/test_warmup.py`` fails when the list is stale, and ``python -m pd_implicit.warmup --record`` rewrites
it from a demo run.

Kernels are compiled exactly as the run would compile them (same function, same types, same options), so the
results are bit for bit those of a lazily compiled run.
"""
from __future__ import annotations

import importlib
import os
import sys
import time

#: set to 0 to compile lazily in the one process, as before (the benchmark's "before" figure)
ENV_SWITCH = "PD_IMPLICIT_PARALLEL_COMPILE"


def _types_namespace():
    from numba.core import types

    ns = {k: getattr(types, k) for k in dir(types) if not k.startswith("_")}
    ns.update({"bool": types.boolean, "none": types.none})
    return ns


def parse_signature(text: str):
    """A recorded signature ``"(int64, Array(float64, 1, 'C', False, aligned=True), ...)"`` (the ``repr`` of
    Numba's argument types) as a tuple of Numba types."""
    sig = eval(text, {"__builtins__": {}}, _types_namespace())   # text from warmup_kernels.py, not user input
    return sig if isinstance(sig, tuple) else (sig,)


def dispatcher(module: str, name: str):
    return getattr(importlib.import_module(module), name)


def _compile_entries(entries) -> list:
    """Compile ``entries`` ``[(module, name, signature), ...]`` in this process, in order (a callee compiled
    within its caller is then found in memory); returns ``[(module.name, cpu seconds, error or None)]``."""
    out = []
    for module, name, sig in entries:
        t = time.thread_time()
        err = None
        try:
            dispatcher(module, name).compile(parse_signature(sig))
        except Exception as exc:      # a stale signature: the run compiles the kernel lazily instead
            err = f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"
        out.append((f"{module}.{name}", time.thread_time() - t, err))
    return out


def split(kernels, n: int) -> list:
    """The recorded ``kernels`` (dicts with ``group``, ``cpu``, ``nested``) in ``n`` disjoint lists of whole
    groups, largest group first onto the least loaded list (LPT); each list keeps the recorded order and only
    the kernels the run called from Python (a nested one compiles within its caller, with the caller's types)."""
    cost = {}
    for k in kernels:
        cost[k["group"]] = cost.get(k["group"], 0.0) + k["cpu"]
    bins = [[0.0, set()] for _ in range(n)]
    for g in sorted(cost, key=lambda g: (-cost[g], g)):
        b = min(bins, key=lambda b: b[0])
        b[0] += cost[g]
        b[1].add(g)
    return [[(k["module"], k["name"], k["sig"]) for k in kernels if k["group"] in b[1] and not k["nested"]]
            for b in bins]


def selected(kernels, output: bool) -> list:
    """The entries a run compiles: without ``output`` (no ``--out`` / ``--vtu``) not those marked ``output``."""
    return [k for k in kernels if output or not k.get("output", False)]


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def compile_kernels(kernels=None, processes: int | None = None, report=None, output: bool = False) -> list:
    """Compile ``kernels`` (default: :data:`pd_implicit.warmup_kernels.DEMO`) on ``processes`` processes
    (default ``min(2, cores)``; 1 compiles nothing here: the run compiles lazily); the entries marked ``output``
    (what writing the fields adds) only with ``output``.  ``report(text)`` receives one line per process.
    Returns the per-kernel ``[(name, cpu s, error)]`` of every process."""
    if os.environ.get(ENV_SWITCH, "1") == "0":
        return []
    if kernels is None:
        from .warmup_kernels import DEMO as kernels
    kernels = selected(kernels, output)
    n = processes or min(2, _cores())
    if n < 2 or not kernels:
        return []
    parts = [p for p in split(kernels, n) if p]
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    # fork: the worker starts with Numba and the package already imported (no second import, ~1 s); no Numba
    # thread pool has started yet.  Elsewhere spawn (it imports again).
    ctx = mp.get_context("fork" if "fork" in mp.get_all_start_methods() else "spawn")
    t0 = time.perf_counter()
    results = []
    with ProcessPoolExecutor(max_workers=len(parts) - 1, mp_context=ctx) as pool:
        futures = [pool.submit(_compile_entries, p) for p in parts[1:]]
        mine = _compile_entries(parts[0])
        results.append(mine)
        for f in futures:
            try:
                results.append(f.result())
            except Exception:     # a worker that died: the run compiles its kernels lazily
                results.append([])
    if report:
        for i, r in enumerate(results):
            report(f"compile process {i}: {len(r)} kernels, {sum(c for _, c, _ in r):.1f} s cpu")
        report(f"compiled in {time.perf_counter() - t0:.1f} s on {len(parts)} processes")
    return [row for r in results for row in r]


# ------------------------------------------------------------------ recording the list
def record(argv, *more) -> list:
    """Run ``pd-implicit`` with ``argv`` in this process (from an empty cache: set ``NUMBA_CACHE_DIR``), then with
    each of ``more`` (argument lists), and return the package's kernels they compiled, in order:
    ``{module, name, sig, group, cpu, run}``, ``cpu`` the compile's own thread time (its callees' excluded),
    ``group`` the call tree it belongs to, ``run`` the index of the first run that compiled it (a later run
    compiles only what the earlier ones did not need)."""
    from numba.core import event as ev

    from .cli import main

    stack, rows, parent, compiled = [], [], {}, []

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    class Listener(ev.Listener):
        def on_start(self, event):
            d = event.data["dispatcher"]
            f = d.py_func
            mine = f.__module__.startswith("pd_implicit.") and type(d._cache).__name__ != "NullCache"
            idx = None
            if mine:
                idx = len(rows)
                outer = next((s[0] for s in reversed(stack) if s[0] is not None), None)
                rows.append({"module": f.__module__, "name": f.__qualname__,
                             "sig": repr(tuple(event.data["args"])), "cpu": 0.0, "nested": outer is not None,
                             "run": run})
                parent[idx] = idx
                compiled.append((d, tuple(event.data["args"])))
                if outer is not None:
                    parent[find(idx)] = find(outer)
            stack.append([idx, time.thread_time(), 0.0])

        def on_end(self, event):
            idx, t0, child = stack.pop()
            dt = time.thread_time() - t0
            if stack:
                stack[-1][2] += dt
            if idx is not None:
                rows[idx]["cpu"] = dt - child
            elif stack:              # Numba's own helpers (np.zeros, ...) count to the kernel that needs them
                stack[-1][2] -= dt

    listener = Listener()
    ev.register("numba:compile", listener)
    try:
        for run, args in enumerate((argv,) + more):
            main(list(args))
    finally:
        ev.unregister("numba:compile", listener)
    # a callee compiled before, by another call tree, fires no event when a later kernel calls it, but its code is
    # linked into that kernel's library: join those trees too, so that no kernel is compiled by both processes
    libs = [getattr(d.overloads.get(args), "library", None) for d, args in compiled]
    owner = {id(lib): i for i, lib in enumerate(libs) if lib is not None}
    for i, lib in enumerate(libs):
        for callee in getattr(lib, "_linking_libraries", ()):
            if id(callee) in owner:
                parent[find(i)] = find(owner[id(callee)])
    roots = {}
    for i, r in enumerate(rows):
        r["group"] = roots.setdefault(find(i), len(roots))
    return rows


def write_list(rows, path, argv) -> None:
    lines = ['"""The kernels the demo compiles from an empty cache, with the argument types it compiles them for,',
             "in the order it compiles them (:mod:`pd_implicit.warmup`).  ``group``: the call tree (kernels that",
             "compile together); ``cpu``: its own compile time in seconds on the recording machine (to split the",
             "work).  Generated: ``NUMBA_CACHE_DIR=$(mktemp -d) python -m pd_implicit.warmup --record``",
             f"(ran ``pd-implicit {' '.join(argv)}``); do not edit by hand.\"\"\"", "", "DEMO = ["]
    for r in rows:
        lines.append(f"    {{'module': {r['module']!r}, 'name': {r['name']!r}, 'group': {r['group']}, "
                     f"'cpu': {r['cpu']:.2f}, 'nested': {r['nested']}, 'output': {r['run'] > 0},")
        lines.append(f"     'sig': {r['sig']!r}}},")
    lines.append("]")
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")


RECORD_ARGV = ("demo", "-q")
#: then the same demo writing its fields: what a run with ``--out`` or ``--vtu`` compiles on top (the fields'
#: second-order gradient at one-sided families); listed with ``output`` true
RECORD_OUTPUT_ARGV = ("demo", "-q", "--out", "{tmp}/RESULT.npz")


def _main(argv) -> int:
    if argv[:1] != ["--record"]:
        print("usage: NUMBA_CACHE_DIR=$(mktemp -d) python -m pd_implicit.warmup --record", file=sys.stderr)
        return 2
    import tempfile

    os.environ[ENV_SWITCH] = "0"
    with tempfile.TemporaryDirectory() as tmp:
        rows = record(RECORD_ARGV, [a.format(tmp=tmp) for a in RECORD_OUTPUT_ARGV])
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "warmup_kernels.py")
    write_list(rows, path, RECORD_ARGV + ("then",) + RECORD_OUTPUT_ARGV)
    print(f"{len(rows)} kernel signatures, {len({r['group'] for r in rows})} call trees, "
          f"{sum(r['cpu'] for r in rows):.1f} s cpu -> {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(_main(sys.argv[1:]))
