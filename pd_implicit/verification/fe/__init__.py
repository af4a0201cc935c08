"""Finite element references computed with a third-party library (NGSolve; the optional ``reference`` extra)."""
