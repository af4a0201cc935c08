"""Checks of a whole scene, after its tables are read: point loads and supports outside the holes, and loads
that the supports hold (or that balance on a free plate)."""
from __future__ import annotations

import math

from ..errors import SceneError
from .model import EDGES, LOAD_BLOCK, Scene, holds, support_constraints


def check_places(scene: Scene) -> None:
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


def check_supports(scene: Scene) -> None:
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
