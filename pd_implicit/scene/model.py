"""The scene's typed objects (:class:`Scene` and its tables, frozen dataclasses), the accepted vocabularies and
bounds, and the rules the scene and the discrete model share, here once: which loads excite which DOF block
(:data:`LOAD_BLOCK`), when a set of supports holds a block against rigid motion (:func:`holds`,
:func:`support_constraints`), how deep a fictitious layer is (:func:`layer_depth`)."""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from ..errors import SceneError
from ..geometry import Region
from ..linalg.options import METHODS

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
#: The bond shear strains of ``discretization.shear_strain`` (:mod:`pd_implicit.core.energy`): the trapezoid
#: rule's error removed by a second difference along the bond (default), or the plain trapezoid strain of the
#: earlier model (docs/model.md, "Second-order shear strain")
SHEAR_STRAINS = ("second-order", "trapezoid")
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
    #: the bond shear strain (:data:`SHEAR_STRAINS`)
    shear_strain: str = "second-order"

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
