"""Command line: ``pd-implicit <command> ...``.

Each command lives in :mod:`pd_implicit.commands` as a module with ``add_args(parser)`` and
``run(args) -> int``.  Exit status: 0 solved, 2 invalid input (one line, no traceback), 3 a solver
did not converge (outputs are still written, marked not converged).
"""
from __future__ import annotations

import argparse
import importlib
import sys

from . import __version__

#: (name, module, one-line help)
COMMANDS = [
    ("solve", "solve", "solve a scene file"),
    ("demo", "demo", "solve the embedded demo scene (central crack under pressure)"),
    ("bench", "bench", "benchmark assembly and solve of the out-of-plane block"),
    ("crosscheck", "crosscheck", "solve a scene implicitly and by ADR and compare the two"),
    ("plot", "plot", "plot a field of RESULT.npz (contours, cracks, colour bar) to a PNG"),
    ("validate", "validate", "run the validation suite (seed section 4, in-plane cracks) against references"),
    ("sweep", "sweep", "run a study (many solves of one scene) on Dask, one results table"),
    ("grow", "grow", "grow the cracks of a scene ([growth] table), one implicit solve per step"),
]

EXIT_OK, EXIT_INPUT, EXIT_NOT_CONVERGED = 0, 2, 3


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, status 2 (argparse's default prints the usage too)
        print(f"error: {self.prog}: {message} (see {self.prog} --help)", file=sys.stderr)
        raise SystemExit(EXIT_INPUT)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="pd-implicit", description="Implicit peridynamic flat-shell solver with fracture parameters")
    parser.add_argument("--version", action="version", version=f"pd-implicit {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name, mod, help_ in COMMANDS:
        module = importlib.import_module(f".commands.{mod}", __package__)
        p = sub.add_parser(name, help=help_, description=(module.__doc__ or help_).strip().splitlines()[0])
        module.add_args(p)
        p.set_defaults(_run=module.run)
    return parser


def main(argv=None) -> int:
    from .errors import InputError, SolverError

    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args._run(args) or 0)
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except SolverError as exc:
        print(f"error: solver: {exc}", file=sys.stderr)
        return EXIT_NOT_CONVERGED
    except MemoryError:
        print("error: out of memory: the scene is too large for this machine (use a coarser spacing "
              "or --solver amg)", file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
