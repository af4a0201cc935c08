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
from .geometry import clip_params
from .linalg.direct import pardiso_available
from .linalg.options import DIRECT_BACKENDS, METHODS

__all__ = ["Scene", "SceneError", "load_scene", "load_scene_text", "scene_from_dict", "parse_override",
           "apply_overrides", "holds", "layer_depth"]

EDGES = ("left", "right", "bottom", "top")
SUPPORT_KINDS = ("simply_supported", "clamped", "free")
LOAD_KINDS = ("pressure", "edge_moment", "edge_traction")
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
LOAD_BLOCK = {"pressure": "out_of_plane", "edge_moment": "out_of_plane", "edge_traction": "in_plane"}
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


def holds(block: str, kinds) -> bool:
    """Do supports of these kinds, on these edges, hold ``block`` against its rigid motions?

    ``kinds`` maps each supported edge a piece of the plate touches to its support kind.  Out of plane:
    a clamped edge, or two simply supported edges.  In plane: a clamped edge, or simply supported (roller)
    edges in both directions (one of left/right and one of bottom/top)."""
    ss = [e for e, k in kinds.items() if k == "simply_supported"]
    if any(k == "clamped" for k in kinds.values()):
        return True
    if block == "out_of_plane":
        return len(ss) >= 2
    return any(e in ("left", "right") for e in ss) and any(e in ("bottom", "top") for e in ss)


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
class Support:
    edge: str
    kind: str


@dataclass(frozen=True)
class Load:
    kind: str
    value: float
    edge: str | None = None


@dataclass(frozen=True)
class Solver:
    method: str = "auto"
    rtol: float = 1e-8
    max_iterations: int | None = None
    direct_backend: str = "auto"      # auto (PARDISO when installed, else SuperLU) | pardiso | superlu


@dataclass(frozen=True)
class Fracture:
    domains: tuple[tuple[float, float], ...] = ((4.0, 6.0), (4.0, 7.0), (4.0, 8.0), (4.0, 9.0), (4.0, 10.0))


@dataclass(frozen=True)
class Scene:
    plate: Plate
    material: Material
    discretization: Discretization
    cracks: tuple[Crack, ...] = ()
    supports: tuple[Support, ...] = ()
    loads: tuple[Load, ...] = ()
    solver: Solver = field(default_factory=Solver)
    fracture: Fracture = field(default_factory=Fracture)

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

    @property
    def unsupported(self) -> bool:
        """No edge is supported (the loads must then be self-equilibrated; rigid modes are removed)."""
        return all(self.support_kind(e) == "free" for e in EDGES)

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
_SCHEMA: dict[str, tuple[str, ...]] = {
    "plate": ("width", "length", "thickness"),
    "material": ("E", "nu", "shear_correction"),
    "discretization": ("spacing", "horizon", "surface_correction", "symmetry", "shear_stabilization"),
    "crack": ("start", "end"),
    "support": ("edge", "kind"),
    "load": ("kind", "value", "edge"),
    "solver": ("method", "rtol", "max_iterations", "direct_backend"),
    "fracture": ("domains",),
}
_ARRAY_TABLES = ("crack", "support", "load")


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


def _supports(items: list) -> tuple[Support, ...]:
    supports, seen = [], set()
    for i, s in enumerate(items):
        where = f"support[{i}]"
        edge = _choice(s, "edge", where, EDGES)
        kind = _choice(s, "kind", where, SUPPORT_KINDS)
        if edge in seen:
            raise SceneError(f"{where}.edge", f"edge {edge!r} has more than one support")
        seen.add(edge)
        supports.append(Support(edge=edge, kind=kind))
    return tuple(supports)


def _loads(items: list) -> tuple[Load, ...]:
    loads = []
    for i, ld in enumerate(items):
        where = f"load[{i}]"
        kind = _choice(ld, "kind", where, LOAD_KINDS)
        value = _number(ld, "value", where)
        if kind == "pressure":
            if "edge" in ld:
                raise SceneError(f"{where}.edge", "a pressure acts on the whole plate; remove 'edge'")
            edge = None
        else:
            edge = _choice(ld, "edge", where, EDGES)
        loads.append(Load(kind=kind, value=value, edge=edge))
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


def scene_from_dict(data: dict[str, Any]) -> Scene:
    """Validate a parsed TOML document and build a :class:`Scene`."""
    _check_keys(data)
    plate = _plate(data["plate"])
    scene = Scene(plate=plate, material=_material(data["material"]),
                  discretization=_discretization(data["discretization"], plate),
                  cracks=_cracks(data.get("crack", []), plate), supports=_supports(data.get("support", [])),
                  loads=_loads(data.get("load", [])), solver=_solver(data.get("solver", {})),
                  fracture=_fracture(data.get("fracture", {})))
    _check_supports(scene)
    return scene


def _check_supports(scene: Scene) -> None:
    """Reject a load that no support holds, unless it is self-equilibrated (then rigid modes are removed)."""
    kinds = {s.edge: s.kind for s in scene.supports if s.kind != "free"}
    for block in scene.blocks:
        if holds(block, kinds) or (scene.unsupported and _self_equilibrated(scene, block)):
            continue
        if block == "out_of_plane":
            raise SceneError("support", "the out-of-plane load needs a clamped edge or two simply supported "
                                        "edges (or no supports and self-equilibrated edge moments)")
        why = ("is not self-equilibrated (equal tractions on opposite edges)" if scene.unsupported
               else "is not held against in-plane rigid motion")
        raise SceneError("support", f"the in-plane load {why}: it needs a clamped edge or simply supported "
                                    "(roller) edges in both directions, or no supports and a "
                                    "self-equilibrated load")


def _self_equilibrated(scene: Scene, block: str) -> bool:
    """Uniform edge loads of one block balance: equal values on opposite edges (and no pressure)."""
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
