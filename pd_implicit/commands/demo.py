"""Solve an embedded demo: ``crack`` (default), the seed's central crack (2a/W = 0.3) in a square plate under
pressure; ``holes``, a panel with three holes, a crack from one of them, a patch load, partial and point
supports (issue 15)."""
from __future__ import annotations

from ..gallery import DEMOS
from ..scene import SOLVER_METHODS, load_scene_text
from .solve import solve_and_write


_TITLES = {"crack": "central crack 2a/W = 0.3 in a 2 x 2 x 0.5 mm plate, p0 = 1 MPa, simply supported top and "
                     "bottom (seed section 4.1)",
           "holes": "2 x 1 x 0.05 mm panel, two rivet holes and an elliptical cut-out, a crack from the right hole, "
                    "a patch load, supported on part of the bottom edge, the top edge and one point"}


def add_args(p):
    p.add_argument("--scene", choices=tuple(DEMOS), default="crack", help="which demo (default: crack)")
    p.add_argument("--solver", choices=SOLVER_METHODS, help="override the demo's solver")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override one scene value (repeatable)")
    p.add_argument("--out", metavar="RESULT.npz")
    p.add_argument("--vtu", metavar="RESULT.vtu")
    p.add_argument("--json", metavar="SUMMARY.json")
    p.add_argument("--no-symmetry", action="store_true", help="solve the whole plate (no quarter model)")
    p.add_argument("--print-scene", action="store_true", help="print the demo scene (TOML) and exit")
    p.add_argument("-q", "--quiet", action="store_true")


def run(args) -> int:
    text = DEMOS[args.scene]
    if args.print_scene:
        print(text.strip())
        return 0
    scene = load_scene_text(text, args.overrides)
    if not args.quiet:
        print(f"demo: {_TITLES[args.scene]}")
    kernels = None
    if args.scene == "crack" and not args.solver:   # the run pd_implicit.warmup_kernels was recorded from
        from ..warmup_kernels import DEMO as kernels
    return solve_and_write(scene, args, kernels)
