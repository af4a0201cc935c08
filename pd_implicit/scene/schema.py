"""The scene file's schema: every table's keys (:data:`_SCHEMA`), each a :class:`Key` that carries what the scene
reference documents (type, default, bounds, choices; :mod:`pd_implicit.docgen`) and what the parser checks keys
against."""
from __future__ import annotations

from ..linalg.options import DIRECT_BACKENDS
from .model import (EDGES, HOLE_SHAPES, K_EQ_KINDS, GROWTH_CRITERIA, LOAD_KINDS, MAX_CELLS_PER_SIDE, MAX_DOMAIN_RADIUS,
                    MAX_GROWTH_STEPS, MAX_ITERATIONS, MAX_POINTS, MAX_SHEAR_STABILIZATION, MIN_SHEAR_STABILIZATION,
                    NU_MIN, REGION_SHAPES, RTOL_MIN, SHEAR_STABILIZATION, SHEAR_STRAINS, SOLVER_METHODS, SUPPORT_KINDS,
                    Fracture)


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
            hi=MAX_SHEAR_STABILIZATION),
        Key("shear_strain", "string", "the bond shear strain: the trapezoid rule's O(xi^2) error removed by a second "
                                      "difference of the rotation along the bond, or the earlier trapezoid strain",
            default=SHEAR_STRAINS[0], choices=SHEAR_STRAINS)),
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
