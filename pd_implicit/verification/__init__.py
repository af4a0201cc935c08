"""Checks of the package against itself and against references, runnable from an installed package:
the implicit-vs-ADR cross-check (``crosscheck``) and the validation suite behind ``pd-implicit validate``:
what a case is (``case``), the cases one module per family with their registry (``cases``, reference CSVs
in ``references/``, closed forms in ``closed_form``), the runner (``runner``) and the figures and tables
(``report``); ``suite`` is the former single module's name for them."""
