"""pd_implicit: linear ordinary state-based peridynamic flat shells in one sparse static solve.

Rooms, in the order data flows through them (imports run one way, down this list's dependencies):

``errors``        InputError, SceneError, SolverError (a leaf)
``geometry``      plane geometry (a leaf)
``scene``         TOML scene -> validated :class:`Scene`
``gallery``       the seed's example scenes and the demo, as TOML text
``linalg``        solvers of K u = f that know nothing of plates: direct, AMG, ADR, ``auto``
``core``          the discrete model: grid, symmetry, surface correction, constants, energy kernels,
                  stiffness, matrix-free force, loads, rigid modes, and the block-system builder
``post``          nonlocal gradients, stress resultants, fracture parameters (EDI)
``pipeline``      orchestration: :func:`~pd_implicit.pipeline.run` -> :class:`Result`
``io``            RESULT.npz / SUMMARY.json, ParaView export, pictures
``verification``  the implicit-vs-ADR cross-check and the validation suite
``study``         many solves of one scene on Dask (``pd-implicit sweep``)
``cli`` + ``commands``  the ``pd-implicit`` command (parsing, printing, exit codes)

See docs/architecture.md.
"""
__version__ = "0.1.0"

from .errors import InputError, SceneError, SolverError  # noqa: E402
from .pipeline import Result  # noqa: E402
from .scene import Scene, load_scene, load_scene_text, make_scene  # noqa: E402

__all__ = ["load_scene", "load_scene_text", "make_scene", "solve_scene", "sweep", "Scene", "Result", "InputError", "SceneError",
           "SolverError", "__version__"]


def sweep(study, client=None, **kw):
    """Run a study (a study file's path or :class:`pd_implicit.study.Study`) on Dask; returns the results
    table (:func:`pd_implicit.study.sweep`)."""
    from .study import sweep as _sweep

    return _sweep(study, client, **kw)


def solve_scene(scene, **kw) -> Result:
    """Solve a :class:`Scene` (or a path to a TOML file); returns a :class:`~pd_implicit.pipeline.Result`.
    Keywords are those of :func:`pd_implicit.pipeline.run`."""
    from .pipeline import run

    if not isinstance(scene, Scene):
        scene = load_scene(scene)
    return run(scene, **kw)
