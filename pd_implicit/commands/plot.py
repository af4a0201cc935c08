"""Plot one field of a RESULT.npz: filled contours on the plate, the cracks drawn, a labelled colour bar.

``pd-implicit plot RESULT.npz --output PNG [--field w]``.  Fields: the solution components
``u, v, w, theta_x, theta_y`` (always) and any other per-point array of the NPZ (a key holding an
(N,) array, N = number of points), e.g. ``M_xx`` once the NPZ carries it.

The contours are drawn on the triangulated grid of the PD points (two triangles per grid square);
triangles with an edge a crack cuts (the PD bond test) are left out, so the crack shows as a gap with
the segment drawn in black, and nothing is smeared across it.  Values are the ones at the PD points;
matplotlib interpolates linearly inside each triangle only to draw the contours.
"""
from __future__ import annotations

import os

from ..errors import InputError
from ..io.figures import available_fields, render
from ..io.results import read_npz

_ARG = "RESULT.npz"


def add_args(p):
    p.add_argument("result", metavar=_ARG, help="result file written by solve/demo --out, or a growth run's folder "
                                                "(pd-implicit grow --out DIR: its last step, with the crack paths)")
    p.add_argument("--output", "-o", required=True, metavar="PNG", help="picture to write (.png, .pdf, .svg)")
    p.add_argument("--field", default="w", help="field to plot (default w)")
    p.add_argument("--levels", type=int, default=20, help="number of contour levels (default 20)")
    p.add_argument("--dpi", type=int, default=150, help="resolution of raster output (default 150)")


def run(args) -> int:
    if args.levels < 2:
        raise InputError("--levels", f"must be at least 2, got {args.levels}")
    if args.dpi < 10:
        raise InputError("--dpi", f"must be at least 10, got {args.dpi}")
    src = args.result
    if os.path.isdir(src):                 # a growth run's folder: its last step, the crack paths drawn
        from ..io.growth_output import last_step

        n = last_step(src)
        if n < 0:
            raise InputError(_ARG, f"{src} is a folder without steps/<n>/RESULT.npz (not a growth run)")
        src = os.path.join(src, "steps", str(n), "RESULT.npz")
    data = read_npz(src)
    names = available_fields(data)
    if args.field not in names:
        raise InputError("--field", f"unknown field {args.field!r}; available: {', '.join(names)}")
    render(data, args.field, args.output, levels=args.levels, dpi=args.dpi,
           source=os.path.basename(str(src)))
    return 0
