"""Solve a scene file and write RESULT.npz / SUMMARY.json / RESULT.vtu."""
from __future__ import annotations

import sys

from ..errors import InputError
from ..scene import SOLVER_METHODS, load_scene


def add_args(p):
    p.add_argument("scene", help="scene file (TOML)")
    p.add_argument("--solver", choices=SOLVER_METHODS, help="override [solver].method")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override one scene value, e.g. discretization.spacing=0.00625 (repeatable)")
    p.add_argument("--out", metavar="RESULT.npz", help="write points and displacements")
    p.add_argument("--vtu", metavar="RESULT.vtu", help="write a ParaView file (.vtu or .xdmf)")
    p.add_argument("--json", metavar="SUMMARY.json", help="write the summary")
    p.add_argument("--no-fracture", action="store_true", help="skip the fracture parameters")
    p.add_argument("--adr-history", action="store_true",
                   help="with --solver adr and --vtu: also write the relaxation as a time series "
                        "(<stem>_history.xdmf, one frame per decade of residual)")
    p.add_argument("--no-symmetry", action="store_true",
                   help="solve the whole plate even where the scene is mirror- or point-symmetric (half-turn)")
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")


def progress_printer(quiet: bool):
    if quiet:
        return None

    def say(msg):
        print(f"... {msg}", file=sys.stderr, flush=True)

    return say


def needed_kernels(scene, method: str, symmetry: bool | None = None) -> tuple:
    """Kernels whose compiled code a solve of ``scene`` by ``method`` loads, one or two per path (``module.name``
    as Numba names its cache index files): the assembler's row helper for an assembled K (the direct solvers),
    the bond-only operator's BSR row helper and the V-cycle's restriction for pd-sa (also new in a package upgrade's cache), the matrix-free row sums for ADR;
    with the threaded kernels of a plate whose solved points (the half or quarter under ``symmetry``, default the
    scene's) reach ``linalg.parallel.PARALLEL_MIN_POINTS`` (a large plate run after small ones compiles them then)."""
    from ..core import symmetry as sym
    from ..linalg.parallel import use_threads

    method = method or scene.solver.method
    names = {"adr": ("energy._abs_rows",), "direct": ("energy._assemble_chunk",)}.get(
        method, ("energy._assemble_bsr_chunk", "multigrid._bsr_rmatvec"))
    if use_threads(int(sym.solved_points(scene, symmetry))):
        names += ("energy._bond_coefficients",) + (("multigrid._prolongator_parallel",) if method != "adr" else ())
    return names


def kernels_cached(names=("energy._assemble_chunk",)) -> bool:
    """Has Numba already compiled the kernels ``names`` (``module.function``) into its cache (next to the
    modules or in Numba's user-wide cache, or in ``NUMBA_CACHE_DIR``)?  For the first-run message and the demo's
    two-process compile: a wrong guess costs only time (a needless warm-up loads the kernels from the cache, a
    missed one compiles them lazily, as before)."""
    import glob
    import os

    import pd_implicit

    wheres = [os.environ["NUMBA_CACHE_DIR"]] if os.environ.get("NUMBA_CACHE_DIR") else \
        [os.path.dirname(pd_implicit.__file__), _user_wide_cache()]   # the second: a read-only install's
    return all(any(glob.glob(os.path.join(w, "**", f"{name}-*.nbi"), recursive=True) for w in wheres if w)
               for name in names)


def _user_wide_cache():
    """Where Numba caches the kernels of a package it cannot write next to (``~/.cache/numba``)."""
    try:
        from numba.misc.appdirs import user_cache_dir

        return user_cache_dir(appname="numba", appauthor=False)
    except ImportError:
        return None


def check_output_path(path, field: str) -> None:
    """Refuse an unwritable output path before the solve, as ``--field: problem``."""
    import os

    if os.path.isdir(path):
        raise InputError(field, f"{path} is a directory")
    parent = os.path.dirname(os.path.abspath(path))
    try:
        os.makedirs(parent, exist_ok=True)
    except OSError as exc:
        raise InputError(field, f"cannot create the folder {parent}: {exc.strerror}") from None
    if not os.access(parent, os.W_OK):
        raise InputError(field, f"cannot write in {parent}")


def solve_and_write(scene, args, kernels=None) -> int:
    """Solve ``scene`` and write the outputs ``args`` asks for.  ``kernels``: the signatures the run will
    compile (:mod:`pd_implicit.warmup_kernels`), compiled first on two processes when the cache lacks them."""
    from ..io.results import format_summary, summary_dict, write_json, write_npz
    from ..pipeline import run

    for field in ("out", "json"):
        if getattr(args, field, None):
            check_output_path(getattr(args, field), f"--{field}")
    if getattr(args, "vtu", None):  # reject a bad --vtu path before the solve, not after it
        from ..io.mesh import check_mesh_path

        check_mesh_path(args.vtu)
    symmetry = False if getattr(args, "no_symmetry", False) else None
    if (kernels or not args.quiet) and not kernels_cached(needed_kernels(scene, args.solver, symmetry)):
        if not args.quiet:
            print("... compiling kernels (first run only) ...", file=sys.stderr, flush=True)
        if kernels:
            from ..warmup import compile_kernels

            compile_kernels(kernels, output=bool(getattr(args, "out", None) or getattr(args, "vtu", None)))
    result = run(scene, method=args.solver, fracture=not getattr(args, "no_fracture", False),
                 progress=progress_printer(args.quiet),
                 symmetry=False if getattr(args, "no_symmetry", False) else None,
                 adr_snapshots=[10.0 ** -k for k in range(1, 17)] if getattr(args, "adr_history", False) else ())
    summary = summary_dict(result)
    for note in result.notes:
        if note.startswith("thin plate") and not args.quiet:
            print(f"warning: {note}", file=sys.stderr)
    for field, write in (("out", lambda p: write_npz(result, p)), ("json", lambda p: write_json(summary, p))):
        if getattr(args, field, None):
            try:
                write(getattr(args, field))
            except OSError as exc:
                raise InputError(f"--{field}", f"cannot write {getattr(args, field)}: {exc.strerror}") from None
    if getattr(args, "vtu", None):
        from ..io.mesh import write_mesh

        write_mesh(result, args.vtu)
    if not args.quiet:
        print(format_summary(result, summary))
    if not result.converged:
        print("error: solver: did not reach rtol; outputs are marked not converged", file=sys.stderr)
        return 3
    return 0


def run(args) -> int:
    scene = load_scene(args.scene, args.overrides)
    return solve_and_write(scene, args)
