"""The validation cases behind ``pd-implicit validate``, one module per family, each with its list ``CASES``.

:data:`CASES` is every case by name, in the order ``validate`` lists and runs them: the families in the order
of the lines below, each family's cases in its own order. A new family is a module with a ``CASES`` list and
one line here.
"""
from __future__ import annotations

from ..case import Case
from .paper import CASES as paper              # the seed's section 4: 4.1, 4.2, 4.3, 4.4
from .mixed import CASES as mixed              # mixed-mode cracks (interaction integrals)
from .navier import CASES as navier            # simply supported squares against Navier's series
from .holes import CASES as holes              # holes and free edges (Kirsch, Bowie, bending)
from .thin_crack import CASES as thin_crack    # the central crack on coarse grids (h < dx)
from .inplane import CASES as inplane          # in-plane mode-I cracks against the handbook

FAMILIES: dict[str, list[Case]] = dict(paper=paper, mixed=mixed, navier=navier, holes=holes, thin_crack=thin_crack,
                                       inplane=inplane)
CASES: dict[str, Case] = {c.name: c for family in FAMILIES.values() for c in family}


def get(name: str) -> Case:
    """The case called ``name`` (KeyError naming the known ones otherwise)."""
    if name not in CASES:
        raise KeyError(f"unknown case {name!r}; choose from {', '.join(CASES)}")
    return CASES[name]
