"""Checks of the package against itself and against references, runnable from an installed package:
the implicit-vs-ADR cross-check (``crosscheck``) and the validation suite (``suite``, with its reference
CSVs in ``references/``)."""
