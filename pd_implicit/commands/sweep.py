"""Run a study: many solves of one scene on Dask distributed, one results table.

``pd-implicit sweep STUDY.toml [--out DIR] [--workers N] [--scheduler ADDRESS] [--resume] [--save-fields]``
(the study format: :mod:`pd_implicit.study`).  Writes ``DIR/results.csv`` and ``DIR/cases/<n>/SUMMARY.json``
(and ``RESULT.npz`` with ``--save-fields``).  Exit status: 0 every case solved and converged, 1 some case
failed or did not converge (its row says which and why), 2 invalid input.
"""
from __future__ import annotations

import os

from ..errors import InputError


def _positive(text: str) -> int:
    import argparse

    if not text.isdigit() or int(text) < 1:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 1, got {text!r}")
    return int(text)


def add_args(p):
    p.add_argument("study", help="study file (TOML: base, [[vary]] key/values, mode)")
    p.add_argument("--out", default="pd-implicit-sweep", metavar="DIR",
                   help="results folder (default ./pd-implicit-sweep)")
    p.add_argument("--workers", type=_positive, help="local worker processes (default: the number of cores)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--resume", action="store_true", help="skip the cases whose SUMMARY.json is already there")
    p.add_argument("--save-fields", action="store_true", help="also write each case's RESULT.npz")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar, no table")


def run(args) -> int:
    from ..study import load_study, sweep

    if args.workers and args.scheduler:
        raise InputError("--workers", "give --workers (a local cluster) or --scheduler (an existing one), not both")
    if os.path.exists(args.out) and not os.path.isdir(args.out):
        raise InputError("--out", f"{args.out} exists and is not a folder")
    study = load_study(args.study)
    table = sweep(study, out=args.out, workers=args.workers, scheduler=args.scheduler, resume=args.resume,
                  save_fields=args.save_fields, progress=False if args.quiet else None)
    rows = table.to_dict("records") if hasattr(table, "to_dict") else table
    bad = [r for r in rows if r["status"] != "ok"]
    if not args.quiet:
        print(f"sweep: {len(rows)} case(s), {len(rows) - len(bad)} solved, {len(bad)} not: "
              f"{os.path.join(args.out, 'results.csv')}")
        for r in bad:
            print(f"  case {r['case']}: {r['status']}: {r['error']}")
    return 0 if not bad else 1
