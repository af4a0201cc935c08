"""Run the validation suite (seed section 4 and in-plane mode-I cracks) and check it against references.

``pd-implicit validate [CASE ...] [--quick] [--out DIR] [--spacing DX] [--list]``.  Each case writes
``DIR/<case>[_quick].csv`` (one row per solve, each reference number with its source) and a figure
``DIR/validate_<case>[_quick].png``, and prints one line per solve as it finishes.  ``DIR`` defaults to
``./pd-implicit-validate`` in the current folder (only ``validation/write_validation_md.py`` of a source
checkout writes into ``docs/``).  ``--workers N`` / ``--scheduler ADDRESS``: the solves run as Dask tasks
(:func:`pd_implicit.study.run_tasks`), all the cases' solves at once, the rows come out as they finish.  Exit status: 0 every check passed,
1 a check failed, 2 bad input.
The cases are :mod:`pd_implicit.verification.cases` (installed with the package), run by
:mod:`pd_implicit.verification.runner`, drawn by :mod:`pd_implicit.verification.report`.
"""
from __future__ import annotations

import os
import time

from ..errors import InputError

DEFAULT_OUT = "pd-implicit-validate"


def add_args(p):
    p.add_argument("cases", nargs="*", metavar="CASE", help="cases to run (default: all; --list names them)")
    p.add_argument("--quick", action="store_true", help="coarse spacings and few points (CI), loose stated bands")
    p.add_argument("--out", metavar="DIR", default=DEFAULT_OUT,
                   help=f"write CSVs and figures here (default: ./{DEFAULT_OUT})")
    p.add_argument("--spacing", type=float, help="override every case's spacing")
    p.add_argument("--list", action="store_true", help="list the cases and exit")
    from ..study import add_dask_arguments

    add_dask_arguments(p)


def run(args) -> int:
    from ..verification.cases import CASES

    if args.list:
        for c in CASES.values():
            print(f"{c.name:15s} {c.title}")
        return 0
    names = args.cases or list(CASES)
    for n in names:
        if n not in CASES:
            raise InputError("case", f"unknown case {n!r}; choose from {', '.join(CASES)}")
    if args.spacing is not None and not args.spacing > 0:
        raise InputError("--spacing", f"must be positive, got {args.spacing!r}")
    out = args.out
    if os.path.exists(out) and not os.path.isdir(out):
        raise InputError("--out", f"{out} exists and is not a folder")
    if args.workers is not None and args.workers < 1:
        raise InputError("--workers", f"must be at least 1, got {args.workers}")
    if args.workers and args.scheduler:
        raise InputError("--workers", "give --workers (a local cluster) or --scheduler (an existing one), not both")
    from ..study import dask_client

    t0 = time.perf_counter()
    failed = 0
    with dask_client(args.workers, args.scheduler) as client:
        failed = _run_cases(names, args, out, client)
    print(f"validate: {len(names)} case(s) in {time.perf_counter() - t0:.1f} s, "
          f"{'all checks passed' if not failed else f'{failed} check(s) FAILED'}", flush=True)
    return 0 if not failed else 1


def _run_cases(names, args, out, client) -> int:
    from ..verification.cases import CASES
    from ..verification.report import figure
    from ..verification.runner import run_cases

    failed = 0
    for s in run_cases([CASES[n] for n in names], quick=args.quick, out_dir=out, spacing=args.spacing,
                       say=lambda m: print(m, flush=True), client=client):
        n = s["case"].name
        fig = figure(s, os.path.join(out, f"validate_{n}{'_quick' if args.quick else ''}.png"))
        print(f"{n}: {s['runtime_s']:.1f} s of solves, {s['csv']}, {fig}", flush=True)
        if s["case"].notes:
            print(f"  note: {s['case'].notes}", flush=True)
        for text, ok in s["checks"]:
            print(f"  {'PASS' if ok else 'FAIL'} {text}", flush=True)
            failed += not ok
    return failed
