"""pd_implicit: linear ordinary state-based peridynamic flat shells in one sparse static solve.

Modules, in the order data flows through them:

``scene``           TOML scene -> validated :class:`~pd_implicit.scene.Scene`
``discretization``  points, fictitious layers, boundary map, families, crack masking
``correction``      energy-method surface-correction factors
``material``        PD constants
``operator``        Numba assembly of the exact Hessian (global stiffness) per DOF block
``loads``           load vectors and rigid modes
``solvers``         direct / AMG / ADR behind ``solve``
``pipeline``        orchestration: :func:`~pd_implicit.pipeline.run`
``output``          RESULT.npz, SUMMARY.json, terminal summary
``cli``             the ``pd-implicit`` command
"""
__version__ = "0.1.0"

from .scene import Scene, SceneError, load_scene, load_scene_text  # noqa: E402,F401


def solve_scene(scene, **kw):
    """Solve a :class:`Scene` (or a path to a TOML file); returns a :class:`~pd_implicit.pipeline.Result`."""
    from .pipeline import run

    if not isinstance(scene, Scene):
        scene = load_scene(scene)
    return run(scene, **kw)
