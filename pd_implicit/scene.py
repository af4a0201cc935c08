"""Scene description: TOML -> validated, typed objects.

The format is fixed by ``shared/interface.md``; every rule here raises :class:`SceneError`
with the dotted name of the offending field, so that the command line can print one line and
exit with status 2.  Nothing in this module knows about points, bonds or matrices.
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

from .geometry import clip_params
from .solvers import DIRECT_BACKENDS, pardiso_available

EDGES = ("left", "right", "bottom", "top")
SUPPORT_KINDS = ("simply_supported", "clamped", "free")
LOAD_KINDS = ("pressure", "edge_moment", "edge_traction")
SOLVER_METHODS = ("auto", "direct", "amg", "adr")
#: Lowest accepted Poisson ratio: measured on a free 8 x 9 plate, the corrected K stays positive
#: semi-definite down to -0.85 and turns indefinite at -0.9 (tests/test_operator.py).
NU_MIN = -0.8
#: Smallest accepted relative residual tolerance.
RTOL_MIN = 1e-13
#: Loads that excite each DOF block.
LOAD_BLOCK = {"pressure": "out_of_plane", "edge_moment": "out_of_plane", "edge_traction": "in_plane"}


def layer_depth(horizon: float) -> int:
    """Cells in a fictitious layer: every l >= 1 with l dx < delta + dx/2 (the family's reach)."""
    return int(math.ceil(horizon + 0.5)) - 1


class SceneError(ValueError):
    """Invalid input. ``str(err)`` is one line: ``field: what is wrong``."""

    def __init__(self, field_name: str, message: str):
        self.field = field_name
        self.message = message
        super().__init__(f"{field_name}: {message}")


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
    def blocks(self) -> tuple[str, ...]:
        """DOF blocks excited by the loads, in a fixed order."""
        wanted = {LOAD_BLOCK[ld.kind] for ld in self.loads if ld.value != 0.0}
        return tuple(b for b in ("in_plane", "out_of_plane") if b in wanted)

    def with_solver(self, method: str) -> "Scene":
        if method not in SOLVER_METHODS:
            raise SceneError("solver.method", f"must be one of {', '.join(SOLVER_METHODS)}, got {method!r}")
        return replace(self, solver=replace(self.solver, method=method))


# --------------------------------------------------------------------- parsing
_SCHEMA: dict[str, tuple[str, ...]] = {
    "plate": ("width", "length", "thickness"),
    "material": ("E", "nu", "shear_correction"),
    "discretization": ("spacing", "horizon", "surface_correction", "symmetry"),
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


def _number(tbl: dict, key: str, where: str, *, default=None, positive=False, integer=False) -> float:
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
        out.append(float(v))
    return (out[0], out[1])


def _choice(tbl: dict, key: str, where: str, choices, default=None) -> str:
    name = f"{where}.{key}"
    if key not in tbl:
        if default is None:
            raise SceneError(name, "missing (required)")
        return default
    val = tbl[key]
    if val not in choices:
        raise SceneError(name, f"must be one of {', '.join(choices)}, got {val!r}")
    return val


def _segment_hits_box(p, q, hw, hl) -> bool:
    """Does the closed segment p-q meet the open rectangle (-hw, hw) x (-hl, hl)?"""
    t = clip_params(p[0], p[1], q[0], q[1], -hw, hw, -hl, hl, open_box=True)
    return t is not None and t[0] < t[1]


def scene_from_dict(data: dict[str, Any]) -> Scene:
    """Validate a parsed TOML document and build a :class:`Scene`."""
    if not isinstance(data, dict):
        raise SceneError("scene", "must be a TOML table")
    for key in data:
        if key not in _SCHEMA:
            raise _unknown(key, _SCHEMA, "")
    for key, val in data.items():
        if key in _ARRAY_TABLES:
            if not isinstance(val, list) or not all(isinstance(v, dict) for v in val):
                raise SceneError(key, f"must be an array of tables ([[{key}]])")
            for i, item in enumerate(val):
                for sub in item:
                    if sub not in _SCHEMA[key]:
                        raise _unknown(sub, _SCHEMA[key], f"{key}[{i}].")
        else:
            if not isinstance(val, dict):
                raise SceneError(key, f"must be a table ([{key}])")
            for sub in val:
                if sub not in _SCHEMA[key]:
                    raise _unknown(sub, _SCHEMA[key], f"{key}.")

    for req in ("plate", "material", "discretization"):
        if req not in data:
            raise SceneError(req, "missing section (required)")

    p = data["plate"]
    plate = Plate(
        width=_number(p, "width", "plate", positive=True),
        length=_number(p, "length", "plate", positive=True),
        thickness=_number(p, "thickness", "plate", positive=True),
    )

    m = data["material"]
    E = _number(m, "E", "material", positive=True)
    nu = _number(m, "nu", "material")
    if not -1.0 < nu < 0.5:
        raise SceneError("material.nu", f"must lie in (-1, 0.5), got {nu!r}")
    if nu < NU_MIN:
        raise SceneError("material.nu", f"{nu!r} is below {NU_MIN}: there the surface-corrected PD energy is no "
                                        "longer positive definite at free corners (measured), so no solution is trusted")
    ks = _number(m, "shear_correction", "material", default=5.0 / 6.0, positive=True)
    material = Material(E=E, nu=nu, shear_correction=ks)

    d = data["discretization"]
    dx = _number(d, "spacing", "discretization", positive=True)
    horizon = _number(d, "horizon", "discretization", default=3.015)
    if not 1.0 <= horizon <= 10.0:
        raise SceneError("discretization.horizon", f"must lie in [1, 10] (units of spacing), got {horizon!r}")
    sc = d.get("surface_correction", True)
    if not isinstance(sc, bool):
        raise SceneError("discretization.surface_correction", f"must be true or false, got {sc!r}")
    for name, extent in (("width", plate.width), ("length", plate.length)):
        n = extent / dx
        if abs(n - round(n)) > 1e-9 * max(1.0, n) or round(n) < 1:
            raise SceneError("discretization.spacing",
                             f"plate.{name} = {extent!r} is not a whole multiple of spacing = {dx!r} ({n:.6g} cells)")
    sym = d.get("symmetry", True)
    if not isinstance(sym, bool):
        raise SceneError("discretization.symmetry", f"must be true or false, got {sym!r}")
    disc = Discretization(spacing=dx, horizon=horizon, surface_correction=sc, symmetry=sym)
    min_cells = layer_depth(horizon)
    for name, extent in (("width", plate.width), ("length", plate.length)):
        if round(extent / dx) < max(min_cells, 1):
            raise SceneError("discretization.spacing",
                             f"plate.{name} spans {round(extent / dx)} spacings; at horizon {horizon:g} the plate "
                             f"must span at least {min_cells} (one horizon) in each direction")

    hw, hl = plate.width / 2, plate.length / 2
    cracks = []
    for i, c in enumerate(data.get("crack", [])):
        where = f"crack[{i}]"
        a, b = _point(c, "start", where), _point(c, "end", where)
        if math.hypot(b[0] - a[0], b[1] - a[1]) <= 1e-12 * max(plate.width, plate.length):
            raise SceneError(f"{where}.end", "the crack has zero length (start == end)")
        if not _segment_hits_box(a, b, hw, hl):
            raise SceneError(where, f"the crack {a} -> {b} lies wholly outside the plate")
        cracks.append(Crack(start=a, end=b))

    supports = []
    seen = set()
    for i, s in enumerate(data.get("support", [])):
        where = f"support[{i}]"
        edge = _choice(s, "edge", where, EDGES)
        kind = _choice(s, "kind", where, SUPPORT_KINDS)
        if edge in seen:
            raise SceneError(f"{where}.edge", f"edge {edge!r} has more than one support")
        seen.add(edge)
        supports.append(Support(edge=edge, kind=kind))

    loads = []
    for i, ld in enumerate(data.get("load", [])):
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

    sv = data.get("solver", {})
    method = _choice(sv, "method", "solver", SOLVER_METHODS, default="auto")
    rtol = _number(sv, "rtol", "solver", default=1e-8, positive=True)
    if rtol >= 1.0:
        raise SceneError("solver.rtol", f"must be below 1, got {rtol!r}")
    if rtol < RTOL_MIN:
        raise SceneError("solver.rtol", f"{rtol!r} is below {RTOL_MIN:g}, which double precision cannot reach "
                                        "for these systems (the direct solve ends near 1e-14)")
    maxit = sv.get("max_iterations")
    if maxit is not None:
        maxit = int(_number(sv, "max_iterations", "solver", positive=True, integer=True))
    backend = _choice(sv, "direct_backend", "solver", DIRECT_BACKENDS, default="auto")
    if backend == "pardiso" and not pardiso_available():
        raise SceneError("solver.direct_backend", 'pardiso is not installed (pip install "pd-implicit[fast]"), '
                                                  'use "auto" or "superlu"')
    solver = Solver(method=method, rtol=rtol, max_iterations=maxit, direct_backend=backend)

    fr = data.get("fracture", {})
    if "domains" in fr:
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
            out.append((r_in, r_out))
        fracture = Fracture(domains=tuple(out))
    else:
        fracture = Fracture()

    scene = Scene(plate=plate, material=material, discretization=disc, cracks=tuple(cracks),
                  supports=tuple(supports), loads=tuple(loads), solver=solver, fracture=fracture)
    _check_supports(scene)
    return scene


def _check_supports(scene: Scene) -> None:
    """Reject a load that no support holds, unless it is self-equilibrated (then rigid modes are removed)."""
    kinds = {e: scene.support_kind(e) for e in EDGES}
    if "out_of_plane" in scene.blocks:
        n_ss = sum(k == "simply_supported" for k in kinds.values())
        held = any(k == "clamped" for k in kinds.values()) or n_ss >= 2
        none = all(k == "free" for k in kinds.values())
        if not held and not (none and _out_of_plane_self_equilibrated(scene)):
            raise SceneError("support", "the out-of-plane load needs a clamped edge or two simply supported "
                                        "edges (or no supports and self-equilibrated edge moments)")
    if "in_plane" in scene.blocks:
        clamped = any(k == "clamped" for k in kinds.values())
        ss_x = any(kinds[e] == "simply_supported" for e in ("left", "right"))
        ss_y = any(kinds[e] == "simply_supported" for e in ("bottom", "top"))
        none = all(k == "free" for k in kinds.values())
        held = clamped or (ss_x and ss_y)
        if not held and not (none and _in_plane_self_equilibrated(scene)):
            why = ("is not self-equilibrated (equal tractions on opposite edges)" if none
                   else "is not held against in-plane rigid motion")
            raise SceneError("support", f"the in-plane load {why}: it needs a clamped edge or simply supported "
                                        "(roller) edges in both directions, or no supports and a "
                                        "self-equilibrated load")


def _edge_len(scene: Scene, edge: str) -> float:
    return scene.plate.length if edge in ("left", "right") else scene.plate.width


def _in_plane_self_equilibrated(scene: Scene) -> bool:
    fx = {"left": 0.0, "right": 0.0}
    fy = {"bottom": 0.0, "top": 0.0}
    for ld in scene.loads:
        if ld.kind != "edge_traction":
            continue
        if ld.edge in fx:
            fx[ld.edge] += ld.value
        else:
            fy[ld.edge] += ld.value
    # outward tractions, uniform along an edge: equilibrium needs equal pulls on opposite edges
    return math.isclose(fx["left"], fx["right"], rel_tol=1e-12, abs_tol=0.0) and \
        math.isclose(fy["bottom"], fy["top"], rel_tol=1e-12, abs_tol=0.0)


def _out_of_plane_self_equilibrated(scene: Scene) -> bool:
    if any(ld.kind == "pressure" and ld.value != 0.0 for ld in scene.loads):
        return False
    mx = {"left": 0.0, "right": 0.0}
    my = {"bottom": 0.0, "top": 0.0}
    for ld in scene.loads:
        if ld.kind != "edge_moment":
            continue
        (mx if ld.edge in mx else my)[ld.edge] += ld.value
    return math.isclose(mx["left"], mx["right"], rel_tol=1e-12) and math.isclose(my["bottom"], my["top"], rel_tol=1e-12)


# ------------------------------------------------------------------ file level
def parse_override(text: str) -> tuple[list[str | int], Any]:
    """``section.key=value`` (or ``crack.0.start=[0,0]``) -> (path, value); value parsed as TOML."""
    if "=" not in text:
        raise SceneError("--set", f"expected key=value, got {text!r}")
    key, raw = text.split("=", 1)
    key = key.strip()
    if not key:
        raise SceneError("--set", f"empty key in {text!r}")
    try:
        value = tomllib.loads(f"v = {raw.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw.strip()
    path: list[str | int] = []
    for part in key.replace("[", ".").replace("]", "").split("."):
        if part == "":
            continue
        path.append(int(part) if part.isdigit() else part)
    if not path:
        raise SceneError("--set", f"no field name in {text!r}")
    return path, value


def apply_overrides(data: dict, overrides: list[str]) -> dict:
    data = copy.deepcopy(data)
    for text in overrides or []:
        path, value = parse_override(text)
        node: Any = data
        for i, part in enumerate(path[:-1]):
            nxt = path[i + 1]
            if isinstance(part, int):
                if not isinstance(node, list) or part >= len(node):
                    raise SceneError("--set", f"{text!r}: index {part} does not exist")
                node = node[part]
            else:
                if not isinstance(node, dict):
                    where = ".".join(map(str, path[:i])) or "the scene"
                    raise SceneError("--set", f"{text!r}: {where} is not a table")
                if part not in node:
                    node[part] = [] if isinstance(nxt, int) else {}
                node = node[part]
        last = path[-1]
        if isinstance(last, int):
            raise SceneError("--set", f"{text!r}: the key must end with a field name")
        if not isinstance(node, dict):
            raise SceneError("--set", f"{text!r}: {'.'.join(map(str, path[:-1]))} is not a table")
        node[last] = value
    return data


def load_scene_text(text: str, overrides: list[str] | None = None) -> Scene:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError("scene", f"not valid TOML: {exc}") from None
    return scene_from_dict(apply_overrides(data, overrides or []))


def load_scene(path, overrides: list[str] | None = None) -> Scene:
    try:
        with open(path, "rb") as fh:
            raw = fh.read()
    except OSError as exc:
        raise SceneError("scene", f"cannot read {path}: {exc.strerror}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise SceneError("scene", f"{path} is not UTF-8 text") from None
    return load_scene_text(text, overrides)
