"""Scene description: TOML -> validated, typed objects.

The format is fixed by ``shared/interface.md``; every rule here raises :class:`SceneError`
with the dotted name of the offending field, so that the command line can print one line and
exit with status 2.  Nothing in this module knows about points, bonds or matrices; the rules that
the scene and the discrete model share live here once: which loads excite which DOF block
(:data:`LOAD_BLOCK`), when a set of supports holds a block against rigid motion (:func:`holds`),
how deep a fictitious layer is (:func:`layer_depth`).
"""
from __future__ import annotations

import copy
import difflib
import math
from dataclasses import dataclass, field, replace
from typing import Any

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib

from .errors import InputError, SceneError
from .geometry import Region, clip_params
from .linalg.direct import pardiso_available
from .linalg.options import DIRECT_BACKENDS, METHODS

__all__ = ["Scene", "SceneError", "load_scene", "load_scene_text", "make_scene", "scene_from_dict", "parse_override",
           "apply_overrides", "holds", "layer_depth", "support_constraints"]

EDGES = ("left", "right", "bottom", "top")
SUPPORT_KINDS = ("simply_supported", "clamped", "free", "point")
LOAD_KINDS = ("pressure", "edge_moment", "edge_traction", "patch_pressure", "point_force", "edge_force",
              "edge_shear")
#: edge loads (they carry ``edge`` and may carry ``from``/``to``)
EDGE_LOADS = ("edge_moment", "edge_traction", "edge_force", "edge_shear")
HOLE_SHAPES = ("circle", "ellipse", "polygon")
REGION_SHAPES = ("rectangle", "circle", "ellipse", "polygon")
SOLVER_METHODS = METHODS
#: Lowest accepted Poisson ratio: measured on a free 8 x 9 plate, the corrected K stays positive
#: semi-definite down to -0.85 and turns indefinite at -0.9 (tests/core/test_stiffness.py).
NU_MIN = -0.8
#: Default alpha of the capped transverse-shear stiffness ``k_s G h min(1, h^2 / (alpha dx^2))``
#: (:func:`pd_implicit.core.constants.shear_scale`; chosen by measurement, docs/model.md, issue 16).
SHEAR_STABILIZATION = 1.0
#: Largest accepted alpha: beyond, the shear stiffness of a plate with h ~ dx falls below 1 % of k_s G h and
#: the rotations decouple from w (measured alpha = 0.1 ... 16 in issue 16's study; 1 is the default)
MAX_SHEAR_STABILIZATION = 100.0
#: Smallest non-zero alpha: below it the cap acts only on plates thinner than 1e-3 dx
MIN_SHEAR_STABILIZATION = 1e-6
#: Smallest accepted relative residual tolerance.
RTOL_MIN = 1e-13
#: Loads that excite each DOF block.
LOAD_BLOCK = {"pressure": "out_of_plane", "edge_moment": "out_of_plane", "edge_traction": "in_plane",
              "patch_pressure": "out_of_plane", "point_force": "out_of_plane", "edge_force": "out_of_plane",
              "edge_shear": "in_plane"}
#: Accepted magnitudes of every dimensional number (lengths, moduli, loads): within 15 decades of 1.
#: The model's energies combine them as E h^3, E / delta^3, p W^4 / (E h^3) and square the result (norms,
#: energies); within these bounds every such product stays finite and normal in double precision
#: (the worst case is about 1e270), outside them a result could overflow to inf or NaN.
MAGNITUDE = (1e-15, 1e15)
#: Most cells along one side, and most points of a plate: beyond them no machine holds the system
#: (about 100 bytes a DOF and 3 DOFs a point: 1e8 points would be 30 GB for the vectors of a solve alone).
MAX_CELLS_PER_SIDE = 100_000
MAX_POINTS = 100_000_000
#: Largest accepted iteration cap and fracture domain radius (in spacings).
MAX_ITERATIONS = 10**9
MAX_DOMAIN_RADIUS = 10_000.0


def layer_depth(horizon: float) -> int:
    """Cells in a fictitious layer: every l >= 1 with l dx < delta + dx/2 (the family's reach)."""
    return int(math.ceil(horizon + 0.5)) - 1


#: position of each edge in coordinates normalised by the half-sides (x / (W/2), y / (L/2))
_EDGE_AT = {"left": -1.0, "right": 1.0, "bottom": -1.0, "top": 1.0}


def holds(block: str, kinds, points=()) -> bool:
    """Do these supports hold ``block`` against its three rigid motions?

    ``kinds`` maps each supported edge (that a piece of the plate touches) to its support kind, or to
    ``(kind, (s0, s1))`` with the part of the edge touched, as coordinates along it normalised by the
    half-side (x / (W/2) on bottom and top, y / (L/2) on left and right; the whole edge, -1 ... 1, when not
    given); ``points``: point supports (w = 0) on the piece, in the same normalised coordinates. Each support
    constrains the rigid modes (out of plane ``w = a + b x + c y``; in plane ``u = t_x - r y``,
    ``v = t_y + r x``) along its part of the edge or at its point; the block is held when those constraints
    have rank 3: out of plane a clamped edge, two simply supported edges, an edge and a point off its line,
    three points not on one line; in plane a clamped edge, or simply supported (roller) edges in both
    directions. (Normalising the coordinates is a linear change of the modes: it keeps the rank.)"""
    rows = []
    for e, k in kinds.items():
        kind, span = (k if isinstance(k, tuple) else (k, None))
        if kind not in ("simply_supported", "clamped"):
            continue
        along_x = e in ("bottom", "top")
        at = _EDGE_AT[e]
        for sv in (span if span is not None else (-1.0, 1.0)):
            x, y = (sv, at) if along_x else (at, sv)
            if block == "out_of_plane":
                rows.append((1.0, x, y))                                   # w = 0 on the supported part
            else:
                rows.append((0.0, 1.0, x) if along_x else (1.0, 0.0, -y))  # the normal displacement = 0
                if kind == "clamped":                                      # and the tangential one
                    rows.append((1.0, 0.0, -y) if along_x else (0.0, 1.0, x))
        if block == "out_of_plane" and kind == "clamped":                  # the slope across the edge = 0
            rows.append((0.0, 0.0, 1.0) if along_x else (0.0, 1.0, 0.0))
    if block == "out_of_plane":
        rows += [(1.0, float(x), float(y)) for x, y in points]
    return len(rows) >= 3 and _rank3(rows)


def _rank3(rows) -> bool:
    """Do these rows (3 numbers each) span R^3 (to round-off, relative to their size)?"""
    import numpy as np

    A = np.array(rows, dtype=float)
    A = A / np.maximum(np.abs(A).max(axis=1, keepdims=True), 1e-300)
    sv = np.linalg.svd(A, compute_uv=False)
    return bool(sv.size >= 3 and sv[2] > 1e-9 * sv[0])


@dataclass(frozen=True)
class Plate:
    width: float
    length: float
    thickness: float


@dataclass(frozen=True)
class Material:
    E: float
    nu: float
    shear_correction: float = 5.0 / 6.0

    @property
    def G(self) -> float:
        return self.E / (2.0 * (1.0 + self.nu))

    @property
    def D_over_h3(self) -> float:
        return self.E / (12.0 * (1.0 - self.nu**2))


@dataclass(frozen=True)
class Discretization:
    spacing: float
    horizon: float = 3.015
    surface_correction: bool = True
    symmetry: bool = True          # solve a half/quarter plate where the scene is mirror-symmetric
    #: alpha of the capped shear stiffness k_s G h min(1, h^2 / (alpha dx^2)) (0: the unscaled model;
    #: :func:`pd_implicit.core.constants.shear_scale`)
    shear_stabilization: float = SHEAR_STABILIZATION

    @property
    def layer_depth(self) -> int:
        """Cells in a fictitious layer at this horizon (:func:`layer_depth`)."""
        return layer_depth(self.horizon)


@dataclass(frozen=True)
class Crack:
    start: tuple[float, float]
    end: tuple[float, float]


@dataclass(frozen=True)
class Hole:
    """A cut-out (``[[hole]]``): no material inside ``region``; its rim is a free edge."""
    region: Region


@dataclass(frozen=True)
class Support:
    edge: str | None                       # None for a point support
    kind: str
    span: tuple[float, float] | None = None   # from, to along the edge (None: the whole edge)
    at: tuple[float, float] | None = None     # a point support's place


@dataclass(frozen=True)
class Load:
    kind: str
    value: float
    edge: str | None = None
    span: tuple[float, float] | None = None   # from, to along the edge (edge loads; None: the whole edge)
    region: Region | None = None              # patch_pressure
    at: tuple[float, float] | None = None     # point_force


@dataclass(frozen=True)
class Solver:
    method: str = "auto"
    rtol: float = 1e-8
    max_iterations: int | None = None
    direct_backend: str = "auto"      # auto (PARDISO when installed, else SuperLU) | pardiso | superlu


@dataclass(frozen=True)
class Fracture:
    domains: tuple[tuple[float, float], ...] = ((4.0, 6.0), (4.0, 7.0), (4.0, 8.0), (4.0, 9.0), (4.0, 10.0))


#: direction rules of crack growth (``[growth].criterion``)
GROWTH_CRITERIA = ("max_hoop",)
#: equivalent intensity factors of ``[growth].k_eq`` (:mod:`pd_implicit.growth`)
K_EQ_KINDS = ("hoop", "energy", "opening")
#: most growth steps of one run
MAX_GROWTH_STEPS = 100_000


@dataclass(frozen=True)
class Paris:
    """Paris law ``da/dN = C dK_eq^m``; ``delta`` = load range / load (``1 - R``)."""
    C: float
    m: float
    delta: float = 1.0


@dataclass(frozen=True)
class Growth:
    """The ``[growth]`` table (``pd-implicit grow``): ``increment`` per step and tip (a length), ``steps`` or
    ``final_length`` (the crack's total length at which to stop), the direction ``criterion``, the toughness
    ``k_c`` (None: none), ``paris`` (None: no fatigue) and which ``k_eq``."""
    increment: float
    steps: int | None = None
    final_length: float | None = None
    criterion: str = "max_hoop"
    k_c: float | None = None
    paris: Paris | None = None
    k_eq: str = "hoop"


@dataclass(frozen=True)
class Scene:
    plate: Plate
    material: Material
    discretization: Discretization
    cracks: tuple[Crack, ...] = ()
    supports: tuple[Support, ...] = ()
    loads: tuple[Load, ...] = ()
    solver: Solver = field(default_factory=Solver)
    holes: tuple[Hole, ...] = ()
    fracture: Fracture = field(default_factory=Fracture)
    growth: Growth | None = None

    # ----------------------------------------------------------------- derived
    @property
    def nx(self) -> int:
        return int(round(self.plate.width / self.discretization.spacing))

    @property
    def ny(self) -> int:
        return int(round(self.plate.length / self.discretization.spacing))

    def support_kind(self, edge: str) -> str:
        for s in self.supports:
            if s.edge == edge:
                return s.kind
        return "free"

    def support_span(self, edge: str) -> tuple[float, float] | None:
        """The supported part of an edge (from, to), or None for the whole edge."""
        for s in self.supports:
            if s.edge == edge:
                return s.span
        return None

    @property
    def point_supports(self) -> tuple[tuple[float, float], ...]:
        return tuple(s.at for s in self.supports if s.kind == "point")

    @property
    def unsupported(self) -> bool:
        """Nothing is supported (the loads must then be self-equilibrated; rigid modes are removed)."""
        return all(self.support_kind(e) == "free" for e in EDGES) and not self.point_supports

    @property
    def blocks(self) -> tuple[str, ...]:
        """DOF blocks excited by the loads, in a fixed order."""
        wanted = {LOAD_BLOCK[ld.kind] for ld in self.loads if ld.value != 0.0}
        return tuple(b for b in ("in_plane", "out_of_plane") if b in wanted)

    @property
    def pressure(self) -> float:
        """The total uniform transverse pressure (the sum of the ``pressure`` loads)."""
        return float(sum(ld.value for ld in self.loads if ld.kind == "pressure"))

    def with_solver(self, method: str) -> "Scene":
        if method not in SOLVER_METHODS:
            raise SceneError("solver.method", f"must be one of {', '.join(SOLVER_METHODS)}, got {method!r}")
        return replace(self, solver=replace(self.solver, method=method))


# --------------------------------------------------------------------- parsing
class Key(str):
    """A key of a scene table: its name (it compares and hashes as the name, so the parser checks keys
    against these) with what the scene reference documents (:mod:`pd_implicit.docgen`): ``kind`` (the
    type), ``default`` (:data:`REQUIRED` when the key must be given; None when its absence means "none"),
    ``lo``/``hi`` the bounds of a number (``open_lo``/``open_hi``: excluded), ``choices``, ``doc``.
    ``dimensional`` numbers (lengths, moduli, loads) are also held to :data:`MAGNITUDE`."""

    def __new__(cls, name, kind, doc, *, default=None, lo=None, hi=None, open_lo=False, open_hi=False,
                choices=(), dimensional=False):
        self = super().__new__(cls, name)
        self.kind, self.doc, self.default, self.choices = kind, doc, default, tuple(choices)
        self.lo, self.hi, self.open_lo, self.open_hi, self.dimensional = lo, hi, open_lo, open_hi, dimensional
        return self

    def __reduce__(self):          # pickle and copy (str's own reduction would call __new__ with the name alone)
        kw = {k: getattr(self, k) for k in ("default", "lo", "hi", "open_lo", "open_hi", "choices", "dimensional")}
        return (_key, (str(self), self.kind, self.doc, kw))


def _key(name, kind, doc, kw) -> Key:
    return Key(name, kind, doc, **kw)


#: the ``default`` of a key that must be given
REQUIRED = "(required)"
_POS = dict(lo=0.0, open_lo=True)
_XY = "[x, y]"
_SPAN = ("from", "number", "start of the part of the edge (x on bottom/top, y on left/right; default: the whole edge)")
_SPAN_TO = ("to", "number", "end of the part of the edge (default: the whole edge)")
_SCHEMA: dict[str, tuple[str, ...]] = {
    "plate": (Key("width", "number", "extent along x", default=REQUIRED, dimensional=True, **_POS),
              Key("length", "number", "extent along y", default=REQUIRED, dimensional=True, **_POS),
              Key("thickness", "number", "plate thickness h", default=REQUIRED, dimensional=True, **_POS)),
    "material": (Key("E", "number", "Young's modulus", default=REQUIRED, dimensional=True, **_POS),
                 Key("nu", "number", f"Poisson's ratio (below {NU_MIN} the corrected PD energy is not positive "
                                     "definite at free corners, measured)", default=REQUIRED, lo=NU_MIN, hi=0.5,
                     open_hi=True),
                 Key("shear_correction", "number", "shear correction factor k_s", default=5.0 / 6.0,
                     dimensional=True, **_POS)),
    "discretization": (
        Key("spacing", "number", "grid spacing dx; width / spacing and length / spacing must be whole numbers, at "
                                 f"least one horizon and at most {MAX_CELLS_PER_SIDE:,} ({MAX_POINTS:,} points in all)",
            default=REQUIRED, dimensional=True, **_POS),
        Key("horizon", "number", "horizon delta in units of spacing", default=3.015, lo=1.0, hi=10.0),
        Key("surface_correction", "boolean", "energy-method surface correction", default=True),
        Key("symmetry", "boolean", "solve a half or quarter plate where the scene is symmetric", default=True),
        Key("shear_stabilization", "number", "alpha of the capped shear stiffness k_s G h min(1, h^2 / (alpha dx^2));"
                                             f" 0 (the unscaled model) or in [{MIN_SHEAR_STABILIZATION:g}, "
                                             f"{MAX_SHEAR_STABILIZATION:g}]", default=SHEAR_STABILIZATION, lo=0.0,
            hi=MAX_SHEAR_STABILIZATION)),
    "crack": (Key("start", _XY, "one end of the straight crack", default=REQUIRED),
              Key("end", _XY, "the other end (outside the plate: an edge crack)", default=REQUIRED)),
    "hole": (Key("shape", "string", "the cut-out's shape", default=REQUIRED, choices=HOLE_SHAPES),
             Key("center", _XY, "centre (circle, ellipse)"),
             Key("radius", "number", "radius (circle)", dimensional=True, **_POS),
             Key("semi_axes", "[a, b]", "semi-axes, both positive (ellipse)"),
             Key("angle", "number", "rotation of the first semi-axis from +x, counter-clockwise, degrees (ellipse)",
                 default=0.0, lo=-360.0, hi=360.0),
             Key("vertices", "list of [x, y]", "3 to 10,000 vertices, either orientation, not crossing itself "
                                               "(polygon)")),
    "support": (Key("edge", "string", "the supported edge (not for a point support)", choices=EDGES),
                Key("kind", "string", "support kind", default=REQUIRED, choices=SUPPORT_KINDS),
                Key(*_SPAN), Key(*_SPAN_TO),
                Key("at", _XY, "w = 0 at the plate point nearest to it (kind = \"point\" only)")),
    "load": (Key("kind", "string", "load kind", default=REQUIRED, choices=LOAD_KINDS),
             Key("value", "number", "pressure, moment or force per length, traction, or total force (point_force)",
                 default=REQUIRED, dimensional=True),
             Key("edge", "string", "the loaded edge (edge loads)", choices=EDGES),
             Key(*_SPAN), Key(*_SPAN_TO),
             Key("region", "table", "the patch (patch_pressure): a region table, shapes below"),
             Key("at", _XY, "where a point_force acts")),
    "solver": (Key("method", "string", "linear solver", default="auto", choices=SOLVER_METHODS),
               Key("rtol", "number", "relative residual ||f - K u|| / ||f|| to reach", default=1e-8, lo=RTOL_MIN,
                   hi=1.0, open_hi=True),
               Key("max_iterations", "integer", "iteration cap (default: CG 1000, ADR max(200000, 4 x DOFs))",
                   lo=1, hi=MAX_ITERATIONS),
               Key("direct_backend", "string", "direct solver backend (auto: PARDISO when installed, else SuperLU)",
                   default="auto", choices=DIRECT_BACKENDS)),
    "fracture": (Key("domains", "list of [r_in, r_out]", "EDI domains in spacings, 0 <= r_in < r_out <= "
                                                        f"{MAX_DOMAIN_RADIUS:g}", default=list(map(list, Fracture().domains))),),
    "growth": (Key("increment", "number", "crack advance per step and growing tip (a length, smaller than the plate)",
                   default=REQUIRED, dimensional=True, **_POS),
               Key("steps", "integer", "the number of growth steps (give steps or final_length)", lo=1,
                   hi=MAX_GROWTH_STEPS),
               Key("final_length", "number", "stop when the crack's total length reaches it (give steps or "
                                             "final_length)", dimensional=True, **_POS),
               Key("criterion", "string", "the direction rule: maximum hoop stress (from K_I, K_II on a "
                                          "membrane-dominated tip, K1, K2 on a bending-dominated one)",
                   default="max_hoop", choices=GROWTH_CRITERIA),
               Key("k_c", "number", "toughness: a tip stops when K_eq reaches it", dimensional=True, **_POS),
               Key("paris", "table", "fatigue: da/dN = C dK_eq^m, keys below"),
               Key("k_eq", "string", "the equivalent intensity factor compared with k_c and used by Paris' law",
                   default="hoop", choices=K_EQ_KINDS)),
}
#: keys of ``[growth].paris`` (documented like the schema's)
PARIS_KEYS = (Key("C", "number", "Paris' coefficient C (da/dN = C dK_eq^m)", default=REQUIRED, dimensional=True,
                  **_POS),
              Key("m", "number", "Paris' exponent m", default=REQUIRED, lo=0.0, hi=20.0, open_lo=True),
              Key("delta", "number", "load range / load (give delta or R)", default=1.0, lo=0.0, hi=11.0, open_lo=True),
              Key("R", "number", "load ratio min / max load, delta = 1 - R (give delta or R)", lo=-10.0, hi=1.0,
                  open_hi=True))
#: the keys of a region table (``[[hole]]``, a patch load's ``region``) for each shape
REGION_SHAPE_KEYS = {"circle": ("shape", "center", "radius"), "ellipse": ("shape", "center", "semi_axes", "angle"),
                     "polygon": ("shape", "vertices"), "rectangle": ("shape", "min", "max")}
#: every key of a region table, documented: those of ``[[hole]]`` and a rectangle's corners
REGION_KEYS = (Key("shape", "string", "the region's shape (a hole: no rectangle)", default=REQUIRED,
                   choices=REGION_SHAPES),) + _SCHEMA["hole"][1:] + (
    Key("min", _XY, "lower-left corner (rectangle)"), Key("max", _XY, "upper-right corner (rectangle)"))
_ARRAY_TABLES = ("crack", "hole", "support", "load")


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
                          shear_stabilization=alpha)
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
    _check_places(scene)
    _check_supports(scene)
    if scene.growth is not None and not scene.cracks:
        raise SceneError("growth", "the scene has no [[crack]] to grow")
    return scene


def _check_places(scene: Scene) -> None:
    """A point force or point support inside a hole, a patch wholly inside one: input errors naming them."""
    for i, ld in enumerate(scene.loads):
        if ld.at is not None:
            for k, h in enumerate(scene.holes):
                if h.region.contains(*ld.at):
                    raise SceneError(f"load[{i}].at", f"{list(ld.at)} lies inside hole[{k}] (no material there)")
    for i, s in enumerate(scene.supports):
        if s.at is not None:
            for k, h in enumerate(scene.holes):
                if h.region.contains(*s.at):
                    raise SceneError(f"support[{i}].at", f"{list(s.at)} lies inside hole[{k}] (no material there)")


def support_constraints(scene: Scene, edges=None) -> tuple[dict, list]:
    """The scene's supports as :func:`holds` takes them (normalised coordinates), for ``edges`` (default all)
    and every point support."""
    hw, hl = scene.plate.width / 2, scene.plate.length / 2
    kinds = {}
    for s in scene.supports:
        if s.edge is None or s.kind == "free" or (edges is not None and s.edge not in edges):
            continue
        half = hw if s.edge in ("bottom", "top") else hl
        kinds[s.edge] = (s.kind, None if s.span is None else (s.span[0] / half, s.span[1] / half))
    return kinds, [(p[0] / hw, p[1] / hl) for p in scene.point_supports]


def _check_supports(scene: Scene) -> None:
    """Reject a load that no support holds, unless it is self-equilibrated (then rigid modes are removed)."""
    kinds, points = support_constraints(scene)
    for block in scene.blocks:
        if holds(block, kinds, points) or (scene.unsupported and _self_equilibrated(scene, block)):
            continue
        if block == "out_of_plane":
            raise SceneError("support", "the out-of-plane load needs a clamped edge, two simply supported "
                                        "edges, an edge and a point support off its line or three point supports "
                                        "not on one line (or no supports and a self-equilibrated load)")
        why = ("is not self-equilibrated (equal tractions on opposite edges)" if scene.unsupported
               else "is not held against in-plane rigid motion")
        raise SceneError("support", f"the in-plane load {why}: it needs a clamped edge or simply supported "
                                    "(roller) edges in both directions, or no supports and a "
                                    "self-equilibrated load")


def _self_equilibrated(scene: Scene, block: str) -> bool:
    """Uniform edge loads of one block balance: equal values on opposite edges (and no pressure). Local loads
    (patches, point forces, edge forces and shears, parts of edges) are checked on the discrete load vector
    instead (:func:`pd_implicit.core.modes.check_equilibrium`): True here."""
    if any(LOAD_BLOCK[ld.kind] == block and (ld.kind not in ("pressure", "edge_moment", "edge_traction")
                                             or ld.span is not None) for ld in scene.loads):
        return True
    if block == "out_of_plane" and scene.pressure != 0.0:
        return False
    kind = "edge_moment" if block == "out_of_plane" else "edge_traction"
    total = dict.fromkeys(EDGES, 0.0)
    for ld in scene.loads:
        if ld.kind == kind:
            total[ld.edge] += ld.value
    return (math.isclose(total["left"], total["right"], rel_tol=1e-12, abs_tol=0.0)
            and math.isclose(total["bottom"], total["top"], rel_tol=1e-12, abs_tol=0.0))


# ------------------------------------------------------------------ file level
def parse_key(key: str, label: str = "--set") -> list[str | int]:
    """``section.key`` / ``crack.0.start`` / ``crack[0].start`` -> the path of names and indices."""
    key = key.strip()
    if not key:
        raise SceneError(label, f"empty key in {key!r}")
    path: list[str | int] = []
    for part in key.replace("[", ".").replace("]", "").split("."):
        if part == "":
            continue
        path.append(int(part) if part.isdigit() else part)
    if not path:
        raise SceneError(label, f"no field name in {key!r}")
    return path


def parse_override(text: str) -> tuple[list[str | int], Any]:
    """``section.key=value`` (or ``crack.0.start=[0,0]``) -> (path, value); value parsed as TOML."""
    if "=" not in text:
        raise SceneError("--set", f"expected key=value, got {text!r}")
    key, raw = text.split("=", 1)
    if not key.strip():
        raise SceneError("--set", f"empty key in {text!r}")
    try:
        value = tomllib.loads(f"v = {raw.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw.strip()
    path = parse_key(key)
    if not path:  # pragma: no cover - parse_key refuses it
        raise SceneError("--set", f"no field name in {text!r}")
    return path, value


def assign(data: dict, path: list, value, text: str, label: str = "--set") -> None:
    """Set ``value`` at ``path`` in a parsed scene document (creating missing tables), as ``--set`` does;
    errors name ``label`` and quote ``text``."""
    node: Any = data
    for i, part in enumerate(path[:-1]):
        nxt = path[i + 1]
        if isinstance(part, int):
            if not isinstance(node, list) or part >= len(node):
                raise SceneError(label, f"{text!r}: index {part} does not exist")
            node = node[part]
        else:
            if not isinstance(node, dict):
                where = ".".join(map(str, path[:i])) or "the scene"
                raise SceneError(label, f"{text!r}: {where} is not a table")
            if part not in node:
                node[part] = [] if isinstance(nxt, int) else {}
            node = node[part]
    last = path[-1]
    if isinstance(last, int):
        raise SceneError(label, f"{text!r}: the key must end with a field name")
    if not isinstance(node, dict):
        raise SceneError(label, f"{text!r}: {'.'.join(map(str, path[:-1]))} is not a table")
    node[last] = value


def apply_overrides(data: dict, overrides: list[str]) -> dict:
    data = copy.deepcopy(data)
    for text in overrides or []:
        path, value = parse_override(text)
        assign(data, path, value, text)
    return data


def parse_text(text: str) -> dict:
    """A scene's TOML text as a document (SceneError ``scene`` when it is not TOML)."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError("scene", f"not valid TOML: {exc}") from None


def load_scene_text(text: str, overrides: list[str] | None = None) -> Scene:
    """A :class:`Scene` from the TOML text of a scene file, with ``--set`` style ``overrides``."""
    return scene_from_dict(apply_overrides(parse_text(text), overrides or []))


def load_scene(path, overrides: list[str] | None = None) -> Scene:
    """Read and validate a scene file; a file that cannot be read raises :class:`InputError` (``scene``),
    invalid content :class:`SceneError`."""
    try:
        with open(path, "rb") as fh:
            raw = fh.read()
    except OSError as exc:
        raise InputError("scene", f"cannot read {path}: {exc.strerror}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise InputError("scene", f"{path} is not UTF-8 text") from None
    return load_scene_text(text, overrides)


def make_scene(data: dict[str, Any] | None = None, /, *, overrides: list[str] | None = None, **tables) -> Scene:
    """A :class:`Scene` from Python: a dict shaped like the scene file, and/or its tables as keywords
    (``make_scene(plate=dict(width=2, length=2, thickness=0.5), ..., load=[dict(kind="pressure", value=1)])``;
    a keyword replaces the dict's table of that name). Tuples and NumPy numbers and arrays are read as the
    TOML lists and numbers they stand for; the document then goes through the parser of the scene file
    (:func:`scene_from_dict`, ``overrides`` as ``--set`` applies them), so the checks and the errors
    (:class:`SceneError` naming the field) are those of the file."""
    if data is not None and not isinstance(data, dict):
        raise SceneError("scene", f"must be a dict shaped like the scene file, got {type(data).__name__} "
                                  "(a file: load_scene(path); TOML text: load_scene_text(text))")
    doc = dict(data or {})
    doc.update(tables)
    return scene_from_dict(apply_overrides(_as_document(doc), overrides or []))


def _as_document(value):
    """Python data as the parsed TOML it stands for: tuples and arrays as lists, NumPy scalars as numbers
    (anything else is left for the parser to judge)."""
    if isinstance(value, dict):
        return {k: _as_document(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_as_document(v) for v in value]
    if hasattr(value, "tolist") and hasattr(value, "dtype"):     # a NumPy array or scalar
        return _as_document(value.tolist())
    return value
