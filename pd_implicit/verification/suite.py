"""The validation suite behind ``pd-implicit validate``, by its former single-module name (kept for code that
imports it). Its parts: :mod:`.case` (what a case is, shared helpers), :mod:`.cases` (the registry, one module
per case family), :mod:`.runner` (solving and checking), :mod:`.report` (figures and Markdown tables)."""
from __future__ import annotations

from .case import NO_REFERENCE, PAPER_DOMAINS, Case, Point, reference_rows  # noqa: F401
from .cases import CASES  # noqa: F401
from .report import figure, md_table  # noqa: F401
from .runner import FIELDS, evaluate, read_rows, run_case, run_cases, solve_record  # noqa: F401
