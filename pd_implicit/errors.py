"""The package's error types (a leaf: imports nothing of the package).

``InputError(field, message)``
    Invalid input, reported by the command line as one line ``error: <field>: <message>`` with exit
    status 2 and no traceback.  ``field`` names what is wrong: a scene key (``plate.width``), a command
    line option (``--out``) or argument (``RESULT.npz``).
``SceneError``
    An :class:`InputError` raised while reading or checking a scene (the TOML file and ``--set``).
``SolverError``
    A solve that cannot produce an answer (singular system, out of memory, a missing backend); the
    command line exits with status 3.
"""
from __future__ import annotations

__all__ = ["InputError", "SceneError", "SolverError"]


class InputError(ValueError):
    """Invalid input. ``str(err)`` is one line: ``field: what is wrong``."""

    def __init__(self, field_name: str, message: str):
        self.field = field_name
        self.message = message
        super().__init__(f"{field_name}: {message}")


class SceneError(InputError):
    """Invalid scene input (the TOML file, ``--set`` overrides, or a scene the model cannot hold)."""


class SolverError(RuntimeError):
    """A solve that cannot produce an answer (singular system, out of memory, missing backend)."""
