"""Finite element references computed with third-party libraries (the optional ``reference`` extra).

Nothing here is imported by pd_implicit itself, and importing these modules does not import the FE library:
the solvers import it when they run.  :mod:`.plate`: Reissner-Mindlin plates (NGSolve); :mod:`.plane`: plane
stress, Bowie's cracks at a hole (NGSolve).
"""
