"""Solve a scene implicitly and by ADR, and report how far the two solutions differ.

``pd-implicit crosscheck SCENE.toml [--json OUT] [--set key=value ...] [--implicit METHOD]``

The comparison and its tolerances are :mod:`pd_implicit.verification.crosscheck`.  Exit status: 0 they
agree, 1 they disagree (beyond the bound their residuals imply, or a residual in the assembled K beyond rtol and
the rounding floor), 2 invalid input, 3 one of the solves did not converge, 4 cannot tell (no bound could be
measured, or the residuals allow differences above 1 %: the reason is printed).
"""
from __future__ import annotations

import sys

from ..scene import SOLVER_METHODS, load_scene

EXIT_DISAGREE = 1
EXIT_CANNOT_TELL = 4


def add_args(p):
    p.add_argument("scene", help="scene file (TOML)")
    p.add_argument("--json", metavar="OUT.json", help="write the comparison as JSON")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override one scene value (repeatable)")
    p.add_argument("--implicit", choices=[m for m in SOLVER_METHODS if m != "adr"], default=None,
                   help="implicit method (default: the scene's, or auto when the scene asks for adr)")
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")


def run(args) -> int:
    from ..io.results import json_safe, write_json
    from ..verification.crosscheck import compare, format_report

    scene = load_scene(args.scene, args.overrides)
    rep = compare(scene, args.implicit)
    if args.json:
        write_json(json_safe(rep), args.json)
    if not args.quiet:
        print(format_report(rep))
    if not rep["converged"]:
        print("error: solver: a solve did not reach rtol (see the notes)", file=sys.stderr)
        return 3
    if rep["verdict"] == "disagree":
        print("error: crosscheck: the implicit and ADR solutions disagree: " + rep["failures"][0], file=sys.stderr)
        return EXIT_DISAGREE
    if rep["verdict"] == "cannot tell":
        print("error: crosscheck: cannot tell whether the implicit and ADR solutions agree: " + rep["cannot_tell"][0],
              file=sys.stderr)
        return EXIT_CANNOT_TELL
    return 0
