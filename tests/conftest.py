"""Shared test helpers: scene strings and a writer for scene files.

Other test modules may import from here (``from conftest import write_scene, PRESSURE_SS``).
Keep this small.
"""
from __future__ import annotations

import pathlib

import pytest

#: A small valid out-of-plane scene: 2 x 2 plate, 10 x 10 points, simply supported top and bottom,
#: uniform pressure.  Solves in well under a second with the direct solver.
PRESSURE_SS = """
[plate]
width = 2.0
length = 2.0
thickness = 0.5

[material]
E = 1.0e6
nu = 0.3

[discretization]
spacing = 0.2

[[support]]
edge = "bottom"
kind = "simply_supported"
[[support]]
edge = "top"
kind = "simply_supported"

[[load]]
kind = "pressure"
value = 1.0

[solver]
method = "direct"
rtol = 1e-10
"""

#: The same plate with a central crack (fracture parameters are computed when the module exists).
PRESSURE_SS_CRACK = PRESSURE_SS + """
[[crack]]
start = [-0.3, 0.0]
end = [0.3, 0.0]
"""

#: An unsupported plate pulled by equal tractions on left and right (self-equilibrated, in plane).
TENSION_FREE = """
[plate]
width = 2.0
length = 1.0
thickness = 0.1

[material]
E = 1.0e6
nu = 0.3

[discretization]
spacing = 0.1

[[load]]
kind = "edge_traction"
edge = "left"
value = 1.0
[[load]]
kind = "edge_traction"
edge = "right"
value = 1.0

[solver]
method = "direct"
rtol = 1e-10
"""


def write_scene(tmp_path: pathlib.Path, text: str, name: str = "scene.toml") -> str:
    """Write ``text`` to ``tmp_path/name`` and return the path as a string."""
    path = pathlib.Path(tmp_path) / name
    path.write_text(text)
    return str(path)


@pytest.fixture
def scene_file(tmp_path):
    """``scene_file(text)`` -> path of a scene file holding ``text``."""
    def make(text: str, name: str = "scene.toml") -> str:
        return write_scene(tmp_path, text, name)

    return make


# A 10 x 8 plate with every kind of edge (clamped left, simply supported bottom and top, free right),
# an interior crack off the grid lines and an edge crack from the free edge: exercises mirrored and fixed
# ghosts, corner ghosts, cut bonds and truncated families.
MIXED_EDGES = """
[plate]
width = 1.0
length = 0.8
thickness = 0.1
[material]
E = 1.0e6
nu = 0.3
[discretization]
spacing = 0.1
[[crack]]
start = [-0.25, 0.03]
end = [0.21, 0.03]
[[crack]]
start = [0.6, -0.17]
end = [0.3, -0.17]
[[support]]
edge = "left"
kind = "clamped"
[[support]]
edge = "bottom"
kind = "simply_supported"
[[support]]
edge = "top"
kind = "simply_supported"
[[load]]
kind = "pressure"
value = 1.0
"""
