"""The validation cases behind ``pd-implicit validate``, one module per family, each with its list ``CASES``.

The registry :data:`CASES` is every case by name (lookup: ``CASES[name]``), in the order ``validate`` lists and
runs them: the families in the order of :data:`FAMILIES`, each family's cases in its own order. A new family is
a module with a ``CASES`` list, imported here and named in :data:`FAMILIES`.
"""
from __future__ import annotations

from ..case import Case
from . import paper          # the seed's section 4: 4.1, 4.2, 4.3, 4.4
from . import mixed          # mixed-mode cracks (interaction integrals)
from . import navier         # simply supported squares against Navier's series
from . import holes          # holes and free edges (Kirsch, Bowie, bending)
from . import thin_crack     # the central crack on coarse grids (h < dx)
from . import inplane        # in-plane mode-I cracks against the handbook
from . import growth         # crack growth runs (path, fatigue life)

#: the family modules, in the order ``validate`` lists and runs their cases
FAMILIES = (paper, mixed, navier, holes, thin_crack, inplane, growth)
CASES: dict[str, Case] = {c.name: c for family in FAMILIES for c in family.CASES}
