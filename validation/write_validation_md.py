"""Write docs/validation.md from the full-run CSVs of ``pd-implicit validate`` (validation/results/<case>.csv).

    python3 validation/write_validation_md.py

The page is its template docs/validation.md.in (the prose) with, in place of each ``{{summary}}`` and
``{{case NAME}}`` line, the summary table and each case's table, checks and figure
(:func:`pd_implicit.verification.report.validation_page`). Every number in the tables is read from the CSVs
(PD values, references with their sources, errors, runtimes); the figures docs/figures/validate_<case>.png are
redrawn from the same CSVs. A case whose CSV is missing is reported as not run.
"""
from __future__ import annotations

import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, ROOT)

from pd_implicit.verification.cases import CASES  # noqa: E402
from pd_implicit.verification.report import validation_page  # noqa: E402

RESULTS = os.path.join(HERE, "results")
DOCS = os.path.join(ROOT, "docs")
DOC = os.path.join(DOCS, "validation.md")


def main():
    with open(DOC + ".in") as fh:
        template = fh.read()
    page = validation_page(template, CASES, RESULTS, os.path.join(DOCS, "figures"))
    with open(DOC, "w") as fh:
        fh.write(page)
    print(DOC)


if __name__ == "__main__":
    main()
