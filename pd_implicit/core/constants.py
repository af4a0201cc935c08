"""PD constants (material constants of the energy) of the linear OSPD flat shell (model-notes section 2, with the seed's b/d erratum fixed).

Every energy density W is per unit area at a point; volumes carry the thickness (V = h dx^2 upsilon).

| constant | value |
|---|---|
| a_ip | E h (3 nu - 1) / (4 (1 - nu^2)) |
| b_ip | 3 E / (pi delta^3 (1 + nu)) |
| d    | 2 / (pi h delta^2)  (both blocks) |
| a_b  | E h^3 (3 nu - 1) / (48 (1 - nu^2)) |
| b_b  | E h^2 / (4 pi delta^3 (1 + nu)) |
| C_s  | 3 k_s E / (pi delta^3 (1 + nu)) |
"""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class PDConstants:
    a_ip: float
    b_ip: float
    a_b: float
    b_b: float
    d: float
    C_s: float

    @classmethod
    def of(cls, E: float, nu: float, h: float, delta: float, k_s: float = 5.0 / 6.0) -> "PDConstants":
        return cls(
            a_ip=E * h * (3 * nu - 1) / (4 * (1 - nu**2)),
            b_ip=3 * E / (math.pi * delta**3 * (1 + nu)),
            a_b=E * h**3 * (3 * nu - 1) / (48 * (1 - nu**2)),
            b_b=E * h**2 / (4 * math.pi * delta**3 * (1 + nu)),
            d=2.0 / (math.pi * h * delta**2),
            C_s=3 * k_s * E / (math.pi * delta**3 * (1 + nu)),
        )

    @classmethod
    def of_scene(cls, scene) -> "PDConstants":
        """The constants of a scene's material, thickness and horizon (delta = horizon x spacing)."""
        mat, disc = scene.material, scene.discretization
        return cls.of(mat.E, mat.nu, scene.plate.thickness, disc.horizon * disc.spacing, mat.shear_correction)

    def block(self, name: str) -> tuple[float, float, float, float]:
        """(a, b, d, C_s) of a DOF block; C_s = 0 in plane."""
        if name == "in_plane":
            return self.a_ip, self.b_ip, self.d, 0.0
        if name == "out_of_plane":
            return self.a_b, self.b_b, self.d, self.C_s
        raise KeyError(name)
