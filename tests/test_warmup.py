"""The first run's parallel compile (pd_implicit.warmup, issue 30): the recorded kernel list is what the demo
really compiles (a stale list would only cost time, so this is the test that notices), the split keeps call
trees whole, and a warm-up compile gives the same results as a lazily compiled run."""
from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np

from pd_implicit import warmup
from pd_implicit.warmup_kernels import DEMO

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# the kernels (module, name, repr of the argument types) that a demo run holds when it ends: loaded from the
# cache or compiled (a kernel only called from another one is in its caller's code, not listed, once cached)
# -- after a plain demo, then after the same demo writing its fields (--out: the entries marked ``output``)
_SEEN = r"""
import json, os, sys, tempfile
from numba.core.dispatcher import Dispatcher
from pd_implicit.cli import main

def held():
    seen = []
    for name, mod in list(sys.modules.items()):
        if name.startswith("pd_implicit"):
            for attr, d in vars(mod).items():
                if isinstance(d, Dispatcher) and d.py_func.__module__ == name:
                    seen += [[name, d.py_func.__qualname__, repr(tuple(s))] for s in d.signatures]
    return seen

main(["demo", "-q"])
plain = held()
with tempfile.TemporaryDirectory() as tmp:
    main(["demo", "-q", "--out", os.path.join(tmp, "RESULT.npz")])
print("SEEN" + json.dumps([plain, held()]))
"""


def test_every_recorded_signature_parses_to_a_cached_dispatcher():
    assert DEMO
    for k in DEMO:
        d = warmup.dispatcher(k["module"], k["name"])
        assert type(d._cache).__name__ != "NullCache", k["name"]          # cache=True: the worker's work is kept
        sig = warmup.parse_signature(k["sig"]) if not k["nested"] else None
        assert sig is None or repr(sig) == k["sig"], k["name"]             # the round trip is exact


def test_the_list_is_what_the_demo_compiles():
    # A demo run in its own process (PD_IMPLICIT_PARALLEL_COMPILE=0: lazily, as before): every kernel it calls
    # from Python must be in the list with the same argument types, and every listed top-level signature used.
    env = dict(os.environ, PD_IMPLICIT_PARALLEL_COMPILE="0", PYTHONPATH=ROOT)
    out = subprocess.run([sys.executable, "-c", _SEEN], env=env, capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, out.stderr[-2000:]
    plain, written = ({tuple(s) for s in run} for run in json.loads(out.stdout.split("SEEN", 1)[1]))
    for seen, entries in ((plain, [k for k in DEMO if not k["output"]]), (written, DEMO)):
        listed = {(k["module"], k["name"], k["sig"]) for k in entries}
        top = {(k["module"], k["name"], k["sig"]) for k in entries if not k["nested"]}
        assert top - seen == set(), "listed but not used: rerun python -m pd_implicit.warmup --record"
        assert seen - listed == set(), "used but not listed: rerun python -m pd_implicit.warmup --record"
    assert written - plain, "the fields' kernels are compiled by the plain demo: no entry needs 'output'"


def test_split_keeps_call_trees_whole_and_balances():
    kernels = [{"module": "m", "name": f"k{i}", "sig": "()", "group": g, "cpu": c, "nested": nested}
               for i, (g, c, nested) in enumerate([(0, 5.0, False), (0, 1.0, True), (1, 3.0, False), (2, 2.0, False),
                                                   (3, 1.5, False), (3, 0.5, False)])]
    parts = warmup.split(kernels, 2)
    names = [{n for _, n, _ in p} for p in parts]
    # group 0 (6 s) alone; groups 1, 2, 3 (3 + 2 + 2 = 7 s) together; the nested k1 compiles within k0
    assert names == [{"k0"}, {"k2", "k3", "k4", "k5"}]
    assert [n for _, n, _ in parts[1]] == ["k2", "k3", "k4", "k5"]          # the recorded order is kept
    groups = [{k["group"] for k in kernels if k["name"] in s} for s in names]
    assert groups[0].isdisjoint(groups[1])


def test_the_fields_kernels_are_compiled_only_for_a_run_that_writes_fields():
    plain, written = warmup.selected(DEMO, False), warmup.selected(DEMO, True)
    assert written == DEMO and len(plain) < len(DEMO)
    assert not any(k["output"] for k in plain)


def test_demo_after_a_parallel_cold_compile_is_bit_for_bit_the_lazy_one(tmp_path):
    # Both from an empty cache (their own NUMBA_CACHE_DIR): the lazily compiled run and the one whose kernels two
    # processes compiled first write the same SUMMARY.json (timings aside) and the same arrays.  Slow (two cold
    # compiles, ~1 min of CPU): the one test of the whole path.
    runs = {}
    for mode in ("0", "1"):
        cache = tmp_path / f"cache{mode}"
        env = dict(os.environ, PD_IMPLICIT_PARALLEL_COMPILE=mode, NUMBA_CACHE_DIR=str(cache), PYTHONPATH=ROOT)
        out = subprocess.run([sys.executable, "-m", "pd_implicit", "demo", "--out", str(tmp_path / f"r{mode}.npz"),
                              "--json", str(tmp_path / f"s{mode}.json")], env=env, capture_output=True, text=True,
                             timeout=1800)
        assert out.returncode == 0, out.stderr[-2000:]
        assert "compiling kernels (first run only)" in out.stderr
        with open(tmp_path / f"s{mode}.json") as fh:
            runs[mode] = json.load(fh)
        for d in (runs[mode], runs[mode]["solver"]):
            for key in ("timings_s", "peak_memory_mb"):
                d.pop(key, None)
    assert runs["0"] == runs["1"]
    with np.load(tmp_path / "r0.npz") as a, np.load(tmp_path / "r1.npz") as b:
        assert sorted(a.files) == sorted(b.files)
        for key in a.files:
            assert np.array_equal(a[key], b[key]), key
