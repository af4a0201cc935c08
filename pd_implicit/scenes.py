"""Scene texts of the seed's examples, written once (used by the demo, the benchmarks and validation).

Each function returns TOML text in the format of ``shared/interface.md``; ``load_scene_text`` turns it
into a :class:`~pd_implicit.scene.Scene`.
"""
from __future__ import annotations


def central_crack(*, spacing: float, thickness: float = 0.5, crack_ratio: float = 0.3, width: float = 2.0,
                  E: float = 1.0e6, nu: float = 0.3, pressure: float = 1.0, horizon: float = 3.015,
                  method: str = "auto", rtol: float = 1e-8, domains=None) -> str:
    """Seed section 4.1: a square plate (W = L = 2 mm) with a central crack 2a/W = ``crack_ratio`` along
    y = 0 under uniform pressure, simply supported top and bottom (E = 1000 GPa, nu = 0.3, p0 = 1 MPa;
    W/2h = 2 at the default h = 0.5 mm)."""
    a = crack_ratio * width / 2
    text = f"""
[plate]
width = {width!r}
length = {width!r}
thickness = {thickness!r}

[material]
E = {E!r}
nu = {nu!r}

[discretization]
spacing = {spacing!r}
horizon = {horizon!r}

[[crack]]
start = [{-a!r}, 0.0]
end = [{a!r}, 0.0]

[[support]]
edge = "bottom"
kind = "simply_supported"
[[support]]
edge = "top"
kind = "simply_supported"

[[load]]
kind = "pressure"
value = {pressure!r}

[solver]
method = "{method}"
rtol = {rtol!r}
"""
    if domains is not None:
        text += "\n[fracture]\ndomains = [" + ", ".join(f"[{i:g}, {o:g}]" for i, o in domains) + "]\n"
    return text
