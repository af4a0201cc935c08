"""PD constants (material constants of the energy) of the linear OSPD flat shell (model-notes section 2, with the seed's b/d erratum fixed).

Every energy density W is per unit area at a point; volumes carry the thickness (V = h dx^2 upsilon).

| constant | value |
|---|---|
| a_ip | E h (3 nu - 1) / (4 (1 - nu^2)) |
| b_ip | 3 E / (pi delta^3 (1 + nu)) |
| d    | 2 / (pi h delta^2)  (both blocks) |
| a_b  | E h^3 (3 nu - 1) / (48 (1 - nu^2)) |
| b_b  | E h^2 / (4 pi delta^3 (1 + nu)) |
| C_s  | 3 k_s E / (pi delta^3 (1 + nu)) x shear_scale(h, dx, alpha) |

``shear_second_difference`` is the weight ``c2`` of the bond shear strain's second difference
(:mod:`pd_implicit.core.energy`): 1/12 removes the trapezoid rule's error (``discretization.shear_strain =
"second-order"``, the default), 0 is the trapezoid strain of the earlier model (``"trapezoid"``).  A scene's
constants carry :func:`second_difference_weight`: 0 where the shear cap acts (h <= sqrt(alpha) dx: issue 16's
stabilised model, whose capped stiffness and trapezoid strain were calibrated together, bit for bit), the full
1/12 from h = 2 sqrt(alpha) dx on, continuous between (docs/model.md, "Second-order shear strain").

Stabilised transverse shear (issue 16): the shear term's stiffness is ``k_s G h s`` with the factor
``s = min(1, h^2 / (alpha dx^2))`` (:func:`shear_scale`): for plates thinner than ``sqrt(alpha) dx`` the shear
stiffness is capped at ``k_s G h^3 / (alpha dx^2)``, the thin-plate limit of the stabilised Reissner-Mindlin
elements' ``k_s G h^3 / (h^2 + alpha dx^2)``; at ``h >= sqrt(alpha) dx`` the model is the unscaled one, bit for
bit (every thick-plate result, Table 1 included, is unchanged).  The energy stays the stated quadratic form
(only C_s is scaled; K is its exact Hessian), and it removes the locking of the bond shear strains, whose
spurious part (of order ``xi^2 w_,xxx``, different for every bond length) the unscaled stiffness weighs by
``(dx/h)^2`` against the bending energy.  The post-processing uses the same scaled stiffness
(``Q = k_s s G h gamma``), so the EDI stays the energy release rate of this energy.  ``alpha = 0`` is the
unscaled model.
"""
from __future__ import annotations

import math
from dataclasses import dataclass


#: the weight of a bond's second difference of the rotation in its second-order shear strain: the trapezoid
#: rule's error ``(psi_k + psi_j)/2 - mean(psi) = xi^2 psi''/12`` (:mod:`pd_implicit.core.energy`)
SHEAR_SECOND_DIFFERENCE = 1.0 / 12.0


def shear_scale(h: float, spacing: float, alpha: float) -> float:
    """``min(1, h^2 / (alpha dx^2))``: the factor on the transverse-shear stiffness ``k_s G h`` (and on C_s);
    1 for ``alpha = 0`` (the unscaled model) and wherever ``h >= sqrt(alpha) dx``."""
    cap = alpha * spacing * spacing
    if not cap > h * h:          # alpha = 0, or a plate at least sqrt(alpha) dx thick
        return 1.0
    return h * h / cap


#: the second difference enters fully from this h^2 / (alpha dx^2) on (:func:`second_difference_weight`)
SECOND_DIFFERENCE_FULL_AT = 4.0


def second_difference_weight(h: float, spacing: float, alpha: float) -> float:
    """The weight ``c2`` of the bond shear strain's second difference for a plate of thickness h:
    :data:`SHEAR_SECOND_DIFFERENCE` times ``clip((r - 1) / (R - 1), 0, 1)``, ``r = h^2 / (alpha dx^2)``,
    ``R`` = :data:`SECOND_DIFFERENCE_FULL_AT`: 0 (the trapezoid strain) where the cap acts (``h <= sqrt(alpha) dx``:
    issue 16's stabilised model, bit for bit), the full 1/12 from ``h = 2 sqrt(alpha) dx`` on, linear in ``h^2``
    between (continuous in h); the full 1/12 at every h for ``alpha = 0`` (no cap: the shear term is the plate's
    own).  docs/model.md, "Second-order shear strain"."""
    if alpha == 0.0:
        return SHEAR_SECOND_DIFFERENCE
    r = h * h / (alpha * spacing * spacing)
    return SHEAR_SECOND_DIFFERENCE * min(1.0, max(0.0, (r - 1.0) / (SECOND_DIFFERENCE_FULL_AT - 1.0)))


def scene_second_difference(scene) -> float:
    """The second-difference weight a scene's energy carries: :func:`second_difference_weight` of its plate with
    ``discretization.shear_strain = "second-order"``, 0 with ``"trapezoid"``."""
    disc = scene.discretization
    if disc.shear_strain != "second-order":
        return 0.0
    return second_difference_weight(scene.plate.thickness, disc.spacing, disc.shear_stabilization)


def effective_shear_correction(scene) -> float:
    """``k_s`` times :func:`shear_scale` of a scene: the shear correction the energy actually carries."""
    disc = scene.discretization
    return scene.material.shear_correction * shear_scale(scene.plate.thickness, disc.spacing,
                                                         disc.shear_stabilization)


@dataclass(frozen=True)
class PDConstants:
    a_ip: float
    b_ip: float
    a_b: float
    b_b: float
    d: float
    C_s: float
    shear_second_difference: float = SHEAR_SECOND_DIFFERENCE

    @property
    def second_order_shear(self) -> bool:
        """Whether the bond shear strain carries a second difference (``shear_second_difference > 0``)."""
        return self.shear_second_difference > 0.0

    @classmethod
    def of(cls, E: float, nu: float, h: float, delta: float, k_s: float = 5.0 / 6.0,
           second_difference: float = SHEAR_SECOND_DIFFERENCE) -> "PDConstants":
        """The constants of the table above; ``second_difference`` the shear strain's weight (0: the trapezoid
        strain)."""
        return cls(
            a_ip=E * h * (3 * nu - 1) / (4 * (1 - nu**2)),
            b_ip=3 * E / (math.pi * delta**3 * (1 + nu)),
            a_b=E * h**3 * (3 * nu - 1) / (48 * (1 - nu**2)),
            b_b=E * h**2 / (4 * math.pi * delta**3 * (1 + nu)),
            d=2.0 / (math.pi * h * delta**2),
            C_s=3 * k_s * E / (math.pi * delta**3 * (1 + nu)),
            shear_second_difference=float(second_difference),
        )

    @classmethod
    def of_scene(cls, scene) -> "PDConstants":
        """The constants of a scene's material, thickness and horizon (delta = horizon x spacing), with the
        stabilised shear stiffness (k_s replaced by :func:`effective_shear_correction`) and the shear strain's
        second difference (:func:`second_difference_weight`; ``discretization.shear_strain``)."""
        mat, disc = scene.material, scene.discretization
        return cls.of(mat.E, mat.nu, scene.plate.thickness, disc.horizon * disc.spacing,
                      effective_shear_correction(scene), second_difference=scene_second_difference(scene))

    def block(self, name: str) -> tuple[float, float, float, float]:
        """(a, b, d, C_s) of a DOF block; C_s = 0 in plane."""
        if name == "in_plane":
            return self.a_ip, self.b_ip, self.d, 0.0
        if name == "out_of_plane":
            return self.a_b, self.b_b, self.d, self.C_s
        raise KeyError(name)
