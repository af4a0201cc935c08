"""A parsed scene document (a dict) -> a validated :class:`Scene` (:func:`scene_from_dict`): every key known,
every value read with its type and bounds, each error a :class:`SceneError` naming the dotted field."""
from __future__ import annotations

import difflib
import math
from typing import Any

from ..errors import SceneError
from ..geometry import Region, clip_params
from ..linalg.direct import pardiso_available
from ..linalg.options import DIRECT_BACKENDS
from .checks import check_places, check_supports
from .model import (EDGE_LOADS, EDGES, GROWTH_CRITERIA, HOLE_SHAPES, K_EQ_KINDS, LOAD_KINDS, MAGNITUDE,
                    MAX_CELLS_PER_SIDE, MAX_DOMAIN_RADIUS, MAX_GROWTH_STEPS, MAX_ITERATIONS, MAX_POINTS,
                    MAX_SHEAR_STABILIZATION, MIN_SHEAR_STABILIZATION, NU_MIN, REGION_SHAPES, RTOL_MIN,
                    SHEAR_STABILIZATION, SHEAR_STRAINS, SOLVER_METHODS, SUPPORT_KINDS, Crack, Discretization, Fracture, Growth, Hole,
                    Load, Material, Paris, Plate, Scene, Solver, Support)
from .schema import _ARRAY_TABLES, _SCHEMA, PARIS_KEYS, REGION_SHAPE_KEYS


def _unknown(name: str, known, where: str) -> SceneError:
    close = difflib.get_close_matches(name, list(known), n=1)
    hint = f" (did you mean '{close[0]}'?)" if close else f" (known: {', '.join(known)})"
    return SceneError(f"{where}{name}", f"unknown key{hint}")


def _check_magnitude(name: str, val: float) -> None:
    lo, hi = MAGNITUDE
    if val != 0.0 and not lo <= abs(val) <= hi:
        raise SceneError(name, f"{val!r} is outside the accepted magnitudes [{lo:g}, {hi:g}]: choose units in "
                               "which lengths, moduli and loads lie within 15 decades of 1 (double precision)")


def _number(tbl: dict, key: str, where: str, *, default=None, positive=False, integer=False,
            dimensional=True) -> float:
    """A finite number; ``dimensional``: a length, modulus or load, whose magnitude is bounded
    (:data:`MAGNITUDE`)."""
    name = f"{where}.{key}"
    if key not in tbl:
        if default is None:
            raise SceneError(name, "missing (required)")
        return default
    val = tbl[key]
    if isinstance(val, bool) or not isinstance(val, (int, float)):
        raise SceneError(name, f"must be a number, got {val!r}")
    if not math.isfinite(val):
        raise SceneError(name, f"must be finite, got {val!r}")
    if integer and int(val) != val:
        raise SceneError(name, f"must be a whole number, got {val!r}")
    if positive and val <= 0:
        raise SceneError(name, f"must be positive, got {val!r}")
    if dimensional:
        _check_magnitude(name, float(val))
    return float(val)


def _point(tbl: dict, key: str, where: str) -> tuple[float, float]:
    name = f"{where}.{key}"
    if key not in tbl:
        raise SceneError(name, "missing (required)")
    val = tbl[key]
    if not isinstance(val, list) or len(val) != 2:
        raise SceneError(name, f"must be a pair [x, y], got {val!r}")
    out = []
    for v in val:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise SceneError(name, f"must be a pair of finite numbers, got {val!r}")
        if abs(v) > MAGNITUDE[1]:      # a coordinate may be 0 or tiny (cos 90 deg): only the upper bound
            raise SceneError(name, f"{v!r} is beyond the accepted magnitude {MAGNITUDE[1]:g} (double precision)")
        out.append(float(v))
    return (out[0], out[1])


def _choice(tbl: dict, key: str, where: str, choices, default=None) -> str:
    name = f"{where}.{key}"
    if key not in tbl:
        if default is None:
            raise SceneError(name, "missing (required)")
        return default
    val = tbl[key]
    if not isinstance(val, str) or val not in choices:
        raise SceneError(name, f"must be one of {', '.join(choices)}, got {val!r}")
    return val


def _flag(tbl: dict, key: str, where: str, default: bool) -> bool:
    val = tbl.get(key, default)
    if not isinstance(val, bool):
        raise SceneError(f"{where}.{key}", f"must be true or false, got {val!r}")
    return val


def _segment_hits_box(p, q, hw, hl) -> bool:
    """Does the closed segment p-q meet the open rectangle (-hw, hw) x (-hl, hl)?"""
    t = clip_params(p[0], p[1], q[0], q[1], -hw, hw, -hl, hl, open_box=True)
    return t is not None and t[0] < t[1]


def _check_keys(data: dict) -> None:
    """Every table and key is known (a typo is an error, with the closest known name)."""
    if not isinstance(data, dict):
        raise SceneError("scene", "must be a TOML table")
    for key in data:
        if key not in _SCHEMA:
            raise _unknown(key, _SCHEMA, "")
    for key, val in data.items():
        if key in _ARRAY_TABLES:
            if not isinstance(val, list) or not all(isinstance(v, dict) for v in val):
                raise SceneError(key, f"must be an array of tables ([[{key}]])")
            items = [(f"{key}[{i}].", item) for i, item in enumerate(val)]
        else:
            if not isinstance(val, dict):
                raise SceneError(key, f"must be a table ([{key}])")
            items = [(f"{key}.", val)]
        for where, item in items:
            for sub in item:
                if sub not in _SCHEMA[key]:
                    raise _unknown(sub, _SCHEMA[key], where)
    for req in ("plate", "material", "discretization"):
        if req not in data:
            raise SceneError(req, "missing section (required)")


def _plate(p: dict) -> Plate:
    return Plate(width=_number(p, "width", "plate", positive=True),
                 length=_number(p, "length", "plate", positive=True),
                 thickness=_number(p, "thickness", "plate", positive=True))


def _material(m: dict) -> Material:
    E = _number(m, "E", "material", positive=True)
    nu = _number(m, "nu", "material", dimensional=False)
    if not -1.0 < nu < 0.5:
        raise SceneError("material.nu", f"must lie in (-1, 0.5), got {nu!r}")
    if nu < NU_MIN:
        raise SceneError("material.nu", f"{nu!r} is below {NU_MIN}: there the surface-corrected PD energy is no "
                                        "longer positive definite at free corners (measured), so no solution is trusted")
    ks = _number(m, "shear_correction", "material", default=5.0 / 6.0, positive=True)
    return Material(E=E, nu=nu, shear_correction=ks)


def _discretization(d: dict, plate: Plate) -> Discretization:
    dx = _number(d, "spacing", "discretization", positive=True)
    horizon = _number(d, "horizon", "discretization", default=3.015, dimensional=False)
    if not 1.0 <= horizon <= 10.0:
        raise SceneError("discretization.horizon", f"must lie in [1, 10] (units of spacing), got {horizon!r}")
    sc = _flag(d, "surface_correction", "discretization", True)
    sym = _flag(d, "symmetry", "discretization", True)
    alpha = _number(d, "shear_stabilization", "discretization", default=SHEAR_STABILIZATION, dimensional=False)
    if not (alpha == 0.0 or MIN_SHEAR_STABILIZATION <= alpha <= MAX_SHEAR_STABILIZATION):
        raise SceneError("discretization.shear_stabilization",
                         f"must be 0 (the unscaled shear term) or lie in [{MIN_SHEAR_STABILIZATION:g}, "
                         f"{MAX_SHEAR_STABILIZATION:g}], got {alpha!r}")
    strain = _choice(d, "shear_strain", "discretization", SHEAR_STRAINS, default=SHEAR_STRAINS[0])
    cells = {}
    for name, extent in (("width", plate.width), ("length", plate.length)):
        n = extent / dx
        if not n <= MAX_CELLS_PER_SIDE:
            raise SceneError("discretization.spacing",
                             f"plate.{name} = {extent!r} spans {n:.3g} spacings of {dx!r}: more than "
                             f"{MAX_CELLS_PER_SIDE:,} points a side (no machine holds that system)")
        if abs(n - round(n)) > 1e-9 * max(1.0, n) or round(n) < 1:
            raise SceneError("discretization.spacing",
                             f"plate.{name} = {extent!r} is not a whole multiple of spacing = {dx!r} ({n:.6g} cells)")
        cells[name] = int(round(n))
    if cells["width"] * cells["length"] > MAX_POINTS:
        raise SceneError("discretization.spacing", f"{cells['width']:,} x {cells['length']:,} points exceed "
                                                   f"{MAX_POINTS:,} (no machine holds that system)")
    disc = Discretization(spacing=dx, horizon=horizon, surface_correction=sc, symmetry=sym,
                          shear_stabilization=alpha, shear_strain=strain)
    min_cells = disc.layer_depth
    for name, n in cells.items():
        if n < max(min_cells, 1):
            raise SceneError("discretization.spacing",
                             f"plate.{name} spans {n} spacings; at horizon {horizon:g} the plate "
                             f"must span at least {min_cells} (one horizon) in each direction")
    return disc


def _cracks(items: list, plate: Plate) -> tuple[Crack, ...]:
    hw, hl = plate.width / 2, plate.length / 2
    cracks = []
    for i, c in enumerate(items):
        where = f"crack[{i}]"
        a, b = _point(c, "start", where), _point(c, "end", where)
        if math.hypot(b[0] - a[0], b[1] - a[1]) <= 1e-12 * max(plate.width, plate.length):
            raise SceneError(f"{where}.end", "the crack has zero length (start == end)")
        if not _segment_hits_box(a, b, hw, hl):
            raise SceneError(where, f"the crack {a} -> {b} lies wholly outside the plate")
        cracks.append(Crack(start=a, end=b))
    return tuple(cracks)


def _region(tbl, where: str, shapes, plate: Plate) -> Region:
    """A region table (``[[hole]]`` or a load's ``region``): shape and its keys, checked."""
    if not isinstance(tbl, dict):
        raise SceneError(where, "must be a table, e.g. { shape = \"circle\", center = [0, 0], radius = 0.1 }")
    shape = _choice(tbl, "shape", where, shapes)
    allowed = REGION_SHAPE_KEYS[shape]
    for key in tbl:
        if key not in allowed:
            raise SceneError(f"{where}.{key}", f"not a key of a {shape} (its keys: {', '.join(allowed[1:])})")
    if shape == "circle":
        reg = Region("circle", center=_point(tbl, "center", where), radius=_number(tbl, "radius", where, positive=True))
    elif shape == "ellipse":
        ab = _point(tbl, "semi_axes", where)
        if min(ab) <= 0 or not all(MAGNITUDE[0] <= v <= MAGNITUDE[1] for v in ab):
            raise SceneError(f"{where}.semi_axes", f"must be two positive lengths, got {list(ab)!r}")
        ang = _number(tbl, "angle", where, default=0.0, dimensional=False)
        if abs(ang) > 360.0:
            raise SceneError(f"{where}.angle", f"must lie in [-360, 360] degrees, got {ang!r}")
        reg = Region("ellipse", center=_point(tbl, "center", where), semi_axes=ab, angle=ang)
    elif shape == "rectangle":
        lo, hi = _point(tbl, "min", where), _point(tbl, "max", where)
        if not (lo[0] < hi[0] and lo[1] < hi[1]):
            raise SceneError(f"{where}.max", f"must exceed min in both coordinates, got min {list(lo)}, max {list(hi)}")
        reg = Region("rectangle", lo=lo, hi=hi)
    else:
        verts = tbl.get("vertices")
        if not isinstance(verts, list) or len(verts) < 3:
            raise SceneError(f"{where}.vertices", "must be a list of at least three [x, y] points")
        if len(verts) > 10_000:
            raise SceneError(f"{where}.vertices", f"{len(verts)} vertices: at most 10,000")
        pts = [_point({"v": v}, "v", f"{where}.vertices[{k}]") for k, v in enumerate(verts)]
        reg = Region("polygon", vertices=pts)
        if reg.area() <= 1e-12 * max(plate.width, plate.length) ** 2:
            raise SceneError(f"{where}.vertices", "the polygon has no area (its vertices lie on one line)")
        if _self_intersecting(pts):
            raise SceneError(f"{where}.vertices", "the polygon's outline crosses itself")
    xmin, xmax, ymin, ymax = reg.bounds()
    hw, hl = plate.width / 2, plate.length / 2
    if xmin >= hw or xmax <= -hw or ymin >= hl or ymax <= -hl:
        raise SceneError(where, f"the {shape} lies wholly outside the plate")
    return reg


def _self_intersecting(pts) -> bool:
    n = len(pts)
    if n > 2000:                 # O(n^2): only small outlines are checked
        return False

    def orient(a, b, c):
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

    segs = [(pts[k], pts[(k + 1) % n]) for k in range(n)]
    for i in range(n):
        for j in range(i + 1, n):
            if j == i + 1 or (i == 0 and j == n - 1):
                continue                         # neighbours share a vertex
            (p, q), (r, t) = segs[i], segs[j]
            if (orient(p, q, r) > 0) != (orient(p, q, t) > 0) and (orient(r, t, p) > 0) != (orient(r, t, q) > 0) \
                    and 0.0 not in (orient(p, q, r), orient(p, q, t), orient(r, t, p), orient(r, t, q)):
                return True
    return False


def _holes(items: list, plate: Plate) -> tuple[Hole, ...]:
    holes = []
    for i, h in enumerate(items):
        holes.append(Hole(region=_region(h, f"hole[{i}]", HOLE_SHAPES, plate)))
    return tuple(holes)


def _edge_extent(edge: str, plate: Plate) -> float:
    """Half the length of an edge (its coordinate runs from -this to +this)."""
    return plate.width / 2 if edge in ("bottom", "top") else plate.length / 2


def _span(tbl: dict, where: str, edge: str, plate: Plate):
    """``from``/``to`` along an edge (x on bottom/top, y on left/right), or None for the whole edge."""
    if "from" not in tbl and "to" not in tbl:
        return None
    half = _edge_extent(edge, plate)
    lo = _number(tbl, "from", where, default=-half, dimensional=False)
    hi = _number(tbl, "to", where, default=half, dimensional=False)
    for key, v in (("from", lo), ("to", hi)):
        if abs(v) > MAGNITUDE[1]:
            raise SceneError(f"{where}.{key}", f"{v!r} is beyond the accepted magnitude {MAGNITUDE[1]:g}")
    if not lo < hi:
        raise SceneError(f"{where}.to", f"must be larger than from, got from = {lo!r}, to = {hi!r}")
    if hi <= -half or lo >= half:
        raise SceneError(where, f"from = {lo!r}, to = {hi!r} misses the {edge} edge (it runs from {-half:g} to {half:g})")
    return (max(lo, -half), min(hi, half))


def _inside_plate(p, plate: Plate) -> bool:
    return abs(p[0]) <= plate.width / 2 and abs(p[1]) <= plate.length / 2


def _supports(items: list, plate: Plate) -> tuple[Support, ...]:
    supports, seen = [], set()
    for i, s in enumerate(items):
        where = f"support[{i}]"
        kind = _choice(s, "kind", where, SUPPORT_KINDS)
        if kind == "point":
            for key in ("edge", "from", "to"):
                if key in s:
                    raise SceneError(f"{where}.{key}", "a point support has 'at' only (w = 0 at one place)")
            at = _point(s, "at", where)
            if not _inside_plate(at, plate):
                raise SceneError(f"{where}.at", f"{list(at)} lies outside the plate")
            supports.append(Support(edge=None, kind=kind, at=at))
            continue
        if "at" in s:
            raise SceneError(f"{where}.at", "only a point support (kind = \"point\") has 'at'")
        edge = _choice(s, "edge", where, EDGES)
        if edge in seen:
            raise SceneError(f"{where}.edge", f"edge {edge!r} has more than one support")
        seen.add(edge)
        span = _span(s, where, edge, plate)
        if span is not None and kind == "free":
            raise SceneError(f"{where}.from", "a free edge has no supported part")
        supports.append(Support(edge=edge, kind=kind, span=span))
    return tuple(supports)


def _loads(items: list, plate: Plate) -> tuple[Load, ...]:
    loads = []
    for i, ld in enumerate(items):
        where = f"load[{i}]"
        kind = _choice(ld, "kind", where, LOAD_KINDS)
        value = _number(ld, "value", where)
        allowed = {"pressure": (), "patch_pressure": ("region",), "point_force": ("at",)}.get(kind, ("edge", "from", "to"))
        for key in ("edge", "from", "to", "region", "at"):
            if key in ld and key not in allowed:
                what = {"pressure": "a pressure acts on the whole plate", "patch_pressure": "a patch pressure has 'region'",
                        "point_force": "a point force has 'at'"}.get(kind, f"an {kind} has 'edge' (and 'from', 'to')")
                raise SceneError(f"{where}.{key}", f"{what}; remove '{key}'")
        edge = span = region = at = None
        if kind in EDGE_LOADS:
            edge = _choice(ld, "edge", where, EDGES)
            span = _span(ld, where, edge, plate)
        elif kind == "patch_pressure":
            if "region" not in ld:
                raise SceneError(f"{where}.region", "missing (required): the region the pressure acts on")
            region = _region(ld["region"], f"{where}.region", REGION_SHAPES, plate)
        elif kind == "point_force":
            at = _point(ld, "at", where)
            if not _inside_plate(at, plate):
                raise SceneError(f"{where}.at", f"{list(at)} lies outside the plate")
        loads.append(Load(kind=kind, value=value, edge=edge, span=span, region=region, at=at))
    if not loads or all(ld.value == 0.0 for ld in loads):
        raise SceneError("load", "no non-zero load: add at least one [[load]] with a non-zero value")
    return tuple(loads)


def _solver(sv: dict) -> Solver:
    method = _choice(sv, "method", "solver", SOLVER_METHODS, default="auto")
    rtol = _number(sv, "rtol", "solver", default=1e-8, positive=True, dimensional=False)
    if rtol >= 1.0:
        raise SceneError("solver.rtol", f"must be below 1, got {rtol!r}")
    if rtol < RTOL_MIN:
        raise SceneError("solver.rtol", f"{rtol!r} is below {RTOL_MIN:g}, which double precision cannot reach "
                                        "for these systems (the direct solve ends near 1e-14)")
    maxit = sv.get("max_iterations")
    if maxit is not None:
        maxit = _number(sv, "max_iterations", "solver", positive=True, integer=True, dimensional=False)
        if maxit > MAX_ITERATIONS:
            raise SceneError("solver.max_iterations", f"{maxit:g} is above {MAX_ITERATIONS:,}")
        maxit = int(maxit)
    backend = _choice(sv, "direct_backend", "solver", DIRECT_BACKENDS, default="auto")
    if backend == "pardiso" and not pardiso_available():
        raise SceneError("solver.direct_backend", 'pardiso is not installed (pip install "pd-implicit[fast]"), '
                                                  'use "auto" or "superlu"')
    return Solver(method=method, rtol=rtol, max_iterations=maxit, direct_backend=backend)


def _fracture(fr: dict) -> Fracture:
    if "domains" not in fr:
        return Fracture()
    doms = fr["domains"]
    if not isinstance(doms, list) or not doms:
        raise SceneError("fracture.domains", "must be a non-empty list of [r_in, r_out] pairs")
    out = []
    for k, dm in enumerate(doms):
        name = f"fracture.domains[{k}]"
        if (not isinstance(dm, list) or len(dm) != 2
                or any(isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) for v in dm)):
            raise SceneError(name, f"must be a pair [r_in, r_out] of numbers, got {dm!r}")
        r_in, r_out = float(dm[0]), float(dm[1])
        if not 0.0 <= r_in < r_out:
            raise SceneError(name, f"needs 0 <= r_in < r_out, got {dm!r}")
        if r_out > MAX_DOMAIN_RADIUS:
            raise SceneError(name, f"r_out = {r_out:g} spacings is above {MAX_DOMAIN_RADIUS:g}")
        out.append((r_in, r_out))
    return Fracture(domains=tuple(out))


def _growth(g: dict, plate: Plate) -> Growth:
    """The ``[growth]`` table, every key checked (``shared/interface.md``, "Crack growth")."""
    where = "growth"
    inc = _number(g, "increment", where, positive=True)
    if inc >= max(plate.width, plate.length):
        raise SceneError("growth.increment", f"{inc!r} is not smaller than the plate ({plate.width:g} x {plate.length:g})")
    if ("steps" in g) == ("final_length" in g):
        raise SceneError("growth.steps", "give either steps (the number of steps) or final_length (the crack's "
                                         "total length at which to stop), not " + ("both" if "steps" in g else "neither"))
    steps = final = None
    if "steps" in g:
        steps = int(_number(g, "steps", where, positive=True, integer=True, dimensional=False))
        if steps > MAX_GROWTH_STEPS:
            raise SceneError("growth.steps", f"{steps:,} is above {MAX_GROWTH_STEPS:,}")
    else:
        final = _number(g, "final_length", where, positive=True)
    criterion = _choice(g, "criterion", where, GROWTH_CRITERIA, default="max_hoop")
    k_c = _number(g, "k_c", where, positive=True) if "k_c" in g else None
    k_eq = _choice(g, "k_eq", where, K_EQ_KINDS, default="hoop")
    paris = None
    if "paris" in g:
        pt = g["paris"]
        if not isinstance(pt, dict):
            raise SceneError("growth.paris", "must be a table, e.g. { C = 1e-12, m = 3.0, delta = 1.0 }")
        for key in pt:
            if key not in PARIS_KEYS:
                raise _unknown(key, PARIS_KEYS, "growth.paris.")
        pw = "growth.paris"
        C = _number(pt, "C", pw, positive=True)
        m = _number(pt, "m", pw, positive=True, dimensional=False)
        if m > 20.0:
            raise SceneError("growth.paris.m", f"must lie in (0, 20], got {m!r}")
        if "delta" in pt and "R" in pt:
            raise SceneError("growth.paris.R", "give delta (load range / load) or R (min / max load), not both")
        if "R" in pt:
            R = _number(pt, "R", pw, dimensional=False)
            if not -10.0 <= R < 1.0:
                raise SceneError("growth.paris.R", f"must lie in [-10, 1), got {R!r}")
            delta = 1.0 - R
        else:
            delta = _number(pt, "delta", pw, default=1.0, positive=True, dimensional=False)
            if delta > 11.0:
                raise SceneError("growth.paris.delta", f"must lie in (0, 11], got {delta!r}")
        paris = Paris(C=C, m=m, delta=delta)
    return Growth(increment=inc, steps=steps, final_length=final, criterion=criterion, k_c=k_c, paris=paris,
                  k_eq=k_eq)


def scene_from_dict(data: dict[str, Any]) -> Scene:
    """Validate a parsed TOML document and build a :class:`Scene`."""
    _check_keys(data)
    plate = _plate(data["plate"])
    scene = Scene(plate=plate, material=_material(data["material"]),
                  discretization=_discretization(data["discretization"], plate),
                  cracks=_cracks(data.get("crack", []), plate), supports=_supports(data.get("support", []), plate),
                  loads=_loads(data.get("load", []), plate), solver=_solver(data.get("solver", {})),
                  fracture=_fracture(data.get("fracture", {})), holes=_holes(data.get("hole", []), plate),
                  growth=_growth(data["growth"], plate) if "growth" in data else None)
    check_places(scene)
    check_supports(scene)
    if scene.growth is not None and not scene.cracks:
        raise SceneError("growth", "the scene has no [[crack]] to grow")
    return scene
