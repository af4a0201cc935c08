"""Solve the embedded demo: the seed's central crack (2a/W = 0.3) in a square plate under pressure."""
from __future__ import annotations

from ..gallery import DEMO_SCENE
from ..scene import SOLVER_METHODS, load_scene_text
from .solve import solve_and_write


def add_args(p):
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
    if args.print_scene:
        print(DEMO_SCENE.strip())
        return 0
    scene = load_scene_text(DEMO_SCENE, args.overrides)
    if not args.quiet:
        print("demo: central crack 2a/W = 0.3 in a 2 x 2 x 0.5 mm plate, p0 = 1 MPa, "
              "simply supported top and bottom (seed section 4.1)")
    return solve_and_write(scene, args)
