"""The seed's example scenes and the demo, as TOML text (one emitter, :func:`scene_text`).

Each builder returns TOML text in the format of ``shared/interface.md``; :func:`pd_implicit.load_scene_text`
turns it into a :class:`~pd_implicit.scene.Scene`.  Used by the demo, the benchmarks, the validation
suite and the studies.
"""
from __future__ import annotations

import math


# ---------------------------------------------------------------- the one emitter
def scene_text(*, width, length, thickness, E, nu, spacing, horizon, cracks, supports, loads, method, rtol,
               domains) -> str:
    """TOML text of a plate with straight cracks ``[((x0, y0), (x1, y1)), ...]``, supports
    ``[(edge, kind)]`` and loads ``[(kind, edge or None, value)]``."""
    text = f"""
[plate]
width = {float(width)!r}
length = {float(length)!r}
thickness = {float(thickness)!r}

[material]
E = {float(E)!r}
nu = {float(nu)!r}

[discretization]
spacing = {float(spacing)!r}
horizon = {float(horizon)!r}
"""
    for (x0, y0), (x1, y1) in cracks:
        text += f"\n[[crack]]\nstart = [{float(x0)!r}, {float(y0)!r}]\nend = [{float(x1)!r}, {float(y1)!r}]\n"
    for edge, kind in supports:
        text += f'\n[[support]]\nedge = "{edge}"\nkind = "{kind}"\n'
    for kind, edge, value in loads:
        text += f'\n[[load]]\nkind = "{kind}"\n' + (f'edge = "{edge}"\n' if edge else "") + f"value = {float(value)!r}\n"
    text += f'\n[solver]\nmethod = "{method}"\nrtol = {float(rtol)!r}\n'
    if domains is not None:
        text += "\n[fracture]\ndomains = [" + ", ".join(f"[{i:g}, {o:g}]" for i, o in domains) + "]\n"
    return text


_SS_TOP_BOTTOM = [("bottom", "simply_supported"), ("top", "simply_supported")]


def central_crack(*, spacing: float, thickness: float = 0.5, crack_ratio: float = 0.3, width: float = 2.0,
                  E: float = 1.0e6, nu: float = 0.3, pressure: float = 1.0, horizon: float = 3.015,
                  method: str = "auto", rtol: float = 1e-8, domains=None) -> str:
    """Seed section 4.1: a square plate (W = L = 2 mm) with a central crack 2a/W = ``crack_ratio`` along
    y = 0 under uniform pressure, simply supported top and bottom (E = 1000 GPa, nu = 0.3, p0 = 1 MPa;
    W/2h = 2 at the default h = 0.5 mm)."""
    a = crack_ratio * width / 2
    return scene_text(width=width, length=width, thickness=thickness, E=E, nu=nu, spacing=spacing,
                      horizon=horizon, cracks=[((-a, 0.0), (a, 0.0))], supports=_SS_TOP_BOTTOM,
                      loads=[("pressure", None, pressure)], method=method, rtol=rtol, domains=domains)


def simply_supported_square(*, spacing: float, thickness: float = 0.01, width: float = 1.0, E: float = 1.0,
                            nu: float = 0.3, pressure: float = 1.0, horizon: float = 3.015, method: str = "auto",
                            rtol: float = 1e-10, domains=None) -> str:
    """Navier's plate (issue 16): an uncracked W x W square, simply supported on all four edges, under uniform
    pressure (E = 1, nu = 0.3, p = 1, W = 1 by default)."""
    return scene_text(width=width, length=width, thickness=thickness, E=E, nu=nu, spacing=spacing, horizon=horizon,
                      cracks=[], supports=[(e, "simply_supported") for e in ("left", "right", "bottom", "top")],
                      loads=[("pressure", None, pressure)], method=method, rtol=rtol, domains=domains)


def _central_hole(radius: float) -> str:
    """The TOML of a circular hole of ``radius`` at the plate's centre."""
    return f'\n[[hole]]\nshape = "circle"\ncenter = [0.0, 0.0]\nradius = {float(radius)!r}\n'


def kirsch_plate(*, spacing: float, radius: float = 1.0, width: float = 40.0, thickness: float = 0.1, E: float = 1000.0,
                 nu: float = 0.3, stress: float = 1.0, horizon: float = 3.015, method: str = "amg", rtol: float = 1e-8,
                 domains=None) -> str:
    """Kirsch's problem (issue 15): a free square plate with a central circular hole of ``radius``, pulled by a
    uniform normal stress on its top and bottom edges (self-equilibrated, no supports)."""
    text = scene_text(width=width, length=width, thickness=thickness, E=E, nu=nu, spacing=spacing, horizon=horizon,
                      cracks=[], supports=[], loads=[("edge_traction", "top", stress), ("edge_traction", "bottom", stress)],
                      method=method, rtol=rtol, domains=domains)
    return text + _central_hole(radius)


def free_edge_strip(*, spacing: float, load: str = "edge_traction", width: float = 1.0, length: float = 4.0,
                    thickness: float = 0.1, E: float = 1000.0, nu: float = 0.3, value: float = 1.0,
                    horizon: float = 3.015, method: str = "amg", rtol: float = 1e-8, domains=None) -> str:
    """A free strip ``width`` x ``length`` pulled (``load = "edge_traction"``) or bent (``"edge_moment"``) by a
    uniform load on its top and bottom edges: the exact solution is the uniform stress (or moment) along y with
    the long sides traction free (issue 28's free-edge patch test, docs/boundaries.md)."""
    return scene_text(width=width, length=length, thickness=thickness, E=E, nu=nu, spacing=spacing, horizon=horizon,
                      cracks=[], supports=[], loads=[(load, "top", value), (load, "bottom", value)], method=method,
                      rtol=rtol, domains=domains)


def bowie_plate(*, spacing: float, crack_length: float, radius: float = 1.0, width: float = 20.0, cracks: int = 2,
                thickness: float = 0.1, E: float = 1000.0, nu: float = 0.3, stress: float = 1.0,
                horizon: float = 3.015, method: str = "amg", rtol: float = 1e-8, domains=None) -> str:
    """Bowie's problem (issue 15): :func:`kirsch_plate` with radial cracks of length ``crack_length`` from the
    rim along the x axis, across the load: two symmetric ones (``cracks = 2``, tips at x = +-(R + s)) or one
    (``cracks = 1``, tip at x = R + s). Each crack starts at the hole's centre, so its only tip is the outer end."""
    tip = float(radius) + float(crack_length)
    segs = [((0.0, 0.0), (tip, 0.0))] + ([((0.0, 0.0), (-tip, 0.0))] if cracks == 2 else [])
    text = scene_text(width=width, length=width, thickness=thickness, E=E, nu=nu, spacing=spacing, horizon=horizon,
                      cracks=segs, supports=[],
                      loads=[("edge_traction", "top", stress), ("edge_traction", "bottom", stress)],
                      method=method, rtol=rtol, domains=domains)
    return text + _central_hole(radius)


def bending_hole_plate(*, spacing: float, thickness: float, radius: float = 1.0, width: float = 20.0,
                       E: float = 1000.0, nu: float = 0.3, moment: float = 1.0, horizon: float = 3.015,
                       method: str = "amg", rtol: float = 1e-8, domains=None) -> str:
    """A circular hole of ``radius`` in a free square plate bent by a uniform moment M per length on its top and
    bottom edges (M_yy = M far from the hole; self-equilibrated, no supports): the bending analogue of Kirsch."""
    text = scene_text(width=width, length=width, thickness=thickness, E=E, nu=nu, spacing=spacing, horizon=horizon,
                      cracks=[], supports=[], loads=[("edge_moment", "top", moment), ("edge_moment", "bottom", moment)],
                      method=method, rtol=rtol, domains=domains)
    return text + _central_hole(radius)


def edge_crack_bending(*, spacing: float, thickness: float = 0.5, crack_ratio: float = 0.5, width: float = 1.0,
                       length: float = 2.0, E: float = 210.0e3, nu: float = 0.3, moment: float = 1.0,
                       horizon: float = 3.015, method: str = "auto", rtol: float = 1e-8, domains=None) -> str:
    """Seed section 4.2: a W x L = 1 x 2 mm plate with an edge crack of length a = ``crack_ratio`` W from
    the left edge along y = 0, bending moment M per unit length on the top and bottom edges, simply
    supported top and bottom (E = 210 GPa, nu = 0.3, M = 1 N mm/mm)."""
    a = crack_ratio * width
    x0 = -width / 2 - 2 * spacing  # the crack starts outside the plate: an edge crack
    return scene_text(width=width, length=length, thickness=thickness, E=E, nu=nu, spacing=spacing,
                       horizon=horizon, cracks=[((x0, 0.0), (-width / 2 + a, 0.0))], supports=_SS_TOP_BOTTOM,
                       loads=[("edge_moment", "top", moment), ("edge_moment", "bottom", moment)],
                       method=method, rtol=rtol, domains=domains)


def double_edge_crack_bending(*, spacing: float, thickness: float = 0.5, ligament_ratio: float = 0.5,
                              width: float = 2.0, length: float = 2.0, E: float = 1.0e6, nu: float = 0.3,
                              moment: float = 1.0, horizon: float = 3.015, method: str = "auto",
                              rtol: float = 1e-8, domains=None) -> str:
    """Seed section 4.3: the 4.1 plate (W = L = 2 mm, E = 1000 GPa, nu = 0.3) with two symmetric edge
    cracks along y = 0, the tips 2c = ``ligament_ratio`` W apart (crack length a = W/2 - c each), bending
    moment M on the top and bottom edges, simply supported top and bottom."""
    c = ligament_ratio * width / 2
    out = width / 2 + 2 * spacing
    return scene_text(width=width, length=length, thickness=thickness, E=E, nu=nu, spacing=spacing,
                       horizon=horizon, cracks=[((-out, 0.0), (-c, 0.0)), ((out, 0.0), (c, 0.0))],
                       supports=_SS_TOP_BOTTOM,
                       loads=[("edge_moment", "top", moment), ("edge_moment", "bottom", moment)],
                       method=method, rtol=rtol, domains=domains)


def inclined_crack_bending(*, spacing: float, thickness: float = 1.0, angle_deg: float = 0.0, half_crack: float = 0.5,
                           width: float = 10.0, E: float = 200.0e3, nu: float = 0.3, moment: float = 1.0,
                           horizon: float = 3.015, method: str = "auto", rtol: float = 1e-8, domains=None) -> str:
    """Seed section 4.4: a square plate W = L = 10 mm with a centre crack 2a = 1 mm at ``angle_deg`` to the
    x axis (0: perpendicular to the bending stress), bending moment M on the top and bottom edges, simply
    supported top and bottom (E = 200 GPa)."""
    ca, sa = math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))
    a = half_crack
    return scene_text(width=width, length=width, thickness=thickness, E=E, nu=nu, spacing=spacing,
                       horizon=horizon, cracks=[((-a * ca, -a * sa), (a * ca, a * sa))], supports=_SS_TOP_BOTTOM,
                       loads=[("edge_moment", "top", moment), ("edge_moment", "bottom", moment)],
                       method=method, rtol=rtol, domains=domains)


def tension_crack(*, spacing: float, kind: str = "centre", crack_ratio: float = 0.3, width: float = 2.0,
                  length: float = 4.0, thickness: float = 0.1, E: float = 1.0e6, nu: float = 0.3,
                  stress: float = 1.0, horizon: float = 3.015, method: str = "auto", rtol: float = 1e-8,
                  domains=None) -> str:
    """In-plane mode I: a free plate pulled by a uniform normal stress on its top and bottom edges
    (self-equilibrated, no supports), with a centre crack 2a = ``crack_ratio`` W (``kind = "centre"``) or an
    edge crack a = ``crack_ratio`` W from the left edge (``kind = "edge"``) along y = 0."""
    if kind == "centre":
        a = crack_ratio * width / 2
        cracks = [((-a, 0.0), (a, 0.0))]
    elif kind == "edge":
        cracks = [((-width / 2 - 2 * spacing, 0.0), (-width / 2 + crack_ratio * width, 0.0))]
    else:
        raise ValueError(f"kind must be 'centre' or 'edge', got {kind!r}")
    return scene_text(width=width, length=length, thickness=thickness, E=E, nu=nu, spacing=spacing,
                       horizon=horizon, cracks=cracks, supports=[],
                       loads=[("edge_traction", "top", stress), ("edge_traction", "bottom", stress)],
                       method=method, rtol=rtol, domains=domains)



def inclined_tension_crack(*, spacing: float, angle_deg: float = 45.0, half_crack: float = 0.25, width: float = 6.0,
                           thickness: float = 0.1, E: float = 1.0e3, nu: float = 0.3, stress: float = 1.0,
                           horizon: float = 3.015, method: str = "auto", rtol: float = 1e-8, domains=None,
                           rotate: bool = False) -> str:
    """A centre crack 2a (a = ``half_crack``) at ``angle_deg`` to the x axis in a free square plate ``width``
    wide (24 a by default: close to infinite), pulled by a uniform stress on top and bottom (mixed mode I/II;
    the closed form of the infinite plate is K_I = s sqrt(pi a) cos^2 b, K_II = s sqrt(pi a) sin b cos b).
    ``rotate``: the whole scene turned by +90 degrees (the load on left and right)."""
    c, s = math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))
    p0, p1 = (-half_crack * c, -half_crack * s), (half_crack * c, half_crack * s)
    edges = ("top", "bottom")
    if rotate:
        p0, p1 = (-p0[1], p0[0]), (-p1[1], p1[0])
        edges = ("left", "right")
    return scene_text(width=width, length=width, thickness=thickness, E=E, nu=nu, spacing=spacing, horizon=horizon,
                      cracks=[(p0, p1)], supports=[], loads=[("edge_traction", e, stress) for e in edges],
                      method=method, rtol=rtol, domains=domains)


#: The demo: seed section 4.1 (W = L = 2 mm, W/2h = 2, E = 1000 GPa, nu = 0.3, p0 = 1 MPa, simply supported
#: top and bottom), at a spacing that solves in seconds.
DEMO_SCENE = central_crack(spacing=0.025, domains=[(4, 6), (4, 8), (4, 10)])

#: the second demo (issue 15): a 2 x 1 mm panel (E = 70 GPa, h = 0.05 mm) with three holes -- two rivet holes
#: and an elliptical cut-out -- a crack growing from the right rivet hole, a patch load on part of the panel,
#: simply supported on part of the bottom edge and on the whole top edge, and a column under one point
HOLES_SCENE = """
[plate]
width = 2.0
length = 1.0
thickness = 0.05

[material]
E = 70000.0
nu = 0.33

[discretization]
spacing = 0.0125

[[hole]]
shape = "circle"
center = [-0.5, 0.0]
radius = 0.1

[[hole]]
shape = "circle"
center = [0.5, 0.0]
radius = 0.1

[[hole]]
shape = "ellipse"
center = [0.0, 0.2]
semi_axes = [0.2, 0.08]
angle = 20.0

[[crack]]
start = [0.6, 0.0]
end = [0.8, 0.05]

[[support]]
edge = "bottom"
kind = "simply_supported"
from = -0.8
to = 0.8

[[support]]
edge = "top"
kind = "simply_supported"

[[support]]
kind = "point"
at = [-0.8, -0.3]

[[load]]
kind = "patch_pressure"
value = 1.0
region = { shape = "rectangle", min = [0.2, -0.4], max = [0.9, 0.3] }

[[load]]
kind = "pressure"
value = 0.1

[solver]
method = "auto"
rtol = 1e-8

[fracture]
domains = [[4, 6], [4, 8], [4, 10]]
"""

#: the demos by name (``pd-implicit demo --scene NAME``)
DEMOS = {"crack": DEMO_SCENE, "holes": HOLES_SCENE}
