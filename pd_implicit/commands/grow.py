"""Grow the cracks of a scene step by step, one implicit solve per step (the scene's [growth] table).

``pd-implicit grow SCENE.toml [--out DIR] [--resume] [--path PNG]``: writes DIR/growth.csv, DIR/steps/<n>/
(SUMMARY.json, RESULT.npz, RESULT.vtu), DIR/growth.pvd (ParaView time series), DIR/growth.json
(:mod:`pd_implicit.io.growth_output`).  Exit status as for ``solve``: 0, 2 invalid input, 3 a solve did not
converge (the run stops there; what was solved is written).
"""
from __future__ import annotations

import os
import sys

from ..errors import InputError
from ..scene import SOLVER_METHODS, load_scene

#: picture types of --path (matplotlib's common ones)
PICTURE_TYPES = (".png", ".pdf", ".svg", ".jpg", ".jpeg")


def add_args(p):
    p.add_argument("scene", help="scene file (TOML) with a [growth] table")
    p.add_argument("--out", default="growth", metavar="DIR", help="output folder (default ./growth)")
    p.add_argument("--resume", action="store_true", help="continue a stopped run in DIR (same scene)")
    p.add_argument("--path", metavar="PNG", help="also draw the crack paths over the last step's field")
    p.add_argument("--solver", choices=SOLVER_METHODS, help="override [solver].method")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override one scene value, e.g. growth.steps=5 (repeatable)")
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")


def run(args) -> int:
    from ..growth import grow

    scene = load_scene(args.scene, args.overrides)
    if scene.growth is None:
        raise InputError("growth", "missing section: pd-implicit grow needs a [growth] table in the scene")
    if os.path.exists(args.out) and not os.path.isdir(args.out):
        raise InputError("--out", f"{args.out} is a file, not a folder")
    if not args.resume and os.path.exists(os.path.join(args.out, "state.json")):
        raise InputError("--out", f"{args.out} already holds a growth run: use --resume to continue it, or another --out")
    if args.path and os.path.splitext(args.path)[1].lower() not in PICTURE_TYPES:
        raise InputError("--path", f"{args.path}: the picture must end in {', '.join(PICTURE_TYPES)}")
    say = None if args.quiet else (lambda msg: print(f"... {msg}", file=sys.stderr, flush=True))
    state = grow(scene, args.out, resume=args.resume, method=args.solver, progress=None if not args.quiet else False,
                 path_picture=args.path, say=say)
    if not args.quiet:
        g = scene.growth
        solved = max((h["step"] for h in state.history), default=0)
        print(f"growth: {solved} step(s) solved after the initial solve, criterion {g.criterion}"
              + (f", {state.cycles:.6g} cycles" if g.paris is not None else "") + f"; {state.stopped}")
        for i, t in enumerate(state.tips):
            x = state.vertex(t)
            print(f"  tip {i}: at ({x[0]:.5g}, {x[1]:.5g}), crack length {state.length(t.crack, scene):.5g}, "
                  f"{t.status}" + (f": {t.note}" if t.note else ""))
        print(f"wrote {os.path.join(args.out, 'growth.csv')}, {os.path.join(args.out, 'growth.pvd')}, "
              f"{os.path.join(args.out, 'steps')}/<n>/SUMMARY.json")
    hist = state.history
    if hist and not hist[-1].get("converged", True):
        print("error: solver: did not reach rtol at the last step; the run stopped there", file=sys.stderr)
        return 3
    return 0
