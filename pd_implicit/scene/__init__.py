"""Scene description: TOML -> validated, typed objects.

The format is fixed by ``shared/interface.md``; every rule raises :class:`SceneError` with the dotted name of
the offending field, so that the command line can print one line and exit with status 2. Nothing here knows
about points, bonds or matrices. The parts: :mod:`.model` (the :class:`Scene` dataclasses, the vocabularies and
bounds, and the rules the scene and the discrete model share: :data:`LOAD_BLOCK`, :func:`holds`,
:func:`layer_depth`), :mod:`.schema` (every table's keys, :data:`_SCHEMA`, documented by
:mod:`pd_implicit.docgen`), :mod:`.parse` (a document -> a :class:`Scene`, :func:`scene_from_dict`),
:mod:`.checks` (the whole-scene checks) and :mod:`.document` (TOML text and files, ``--set`` overrides,
:func:`make_scene`). Every public name is importable from ``pd_implicit.scene``.
"""
from __future__ import annotations

# every name below is part of pd_implicit.scene (``from pd_implicit.scene import Crack, NU_MIN, _SCHEMA``)
from ..errors import SceneError  # noqa: F401
from .document import (apply_overrides, assign, load_scene, load_scene_text, make_scene, parse_key,  # noqa: F401
                       parse_override, parse_text)
from .model import (EDGE_LOADS, EDGES, GROWTH_CRITERIA, HOLE_SHAPES, K_EQ_KINDS, LOAD_BLOCK, LOAD_KINDS,  # noqa: F401
                    MAGNITUDE, MAX_CELLS_PER_SIDE, MAX_DOMAIN_RADIUS, MAX_GROWTH_STEPS, MAX_ITERATIONS, MAX_POINTS,
                    MAX_SHEAR_STABILIZATION, MIN_SHEAR_STABILIZATION, NU_MIN, REGION_SHAPES, RTOL_MIN,
                    SHEAR_STABILIZATION, SHEAR_STRAINS, SOLVER_METHODS, SUPPORT_KINDS, Crack, Discretization, Fracture,
                    Growth, Hole, Load, Material, Paris, Plate, Scene, Solver, Support, holds, layer_depth, support_constraints)
from .parse import scene_from_dict  # noqa: F401
from .schema import _SCHEMA, PARIS_KEYS, REGION_KEYS, REGION_SHAPE_KEYS, REQUIRED, Key  # noqa: F401

__all__ = ["Scene", "SceneError", "load_scene", "load_scene_text", "make_scene", "scene_from_dict", "parse_override",
           "apply_overrides", "holds", "layer_depth", "support_constraints"]
