"""Plane geometry shared by the scene checks, the discretization and the export (no dependencies)."""
from __future__ import annotations


def clip_params(x0: float, y0: float, x1: float, y1: float, xmin: float, xmax: float, ymin: float, ymax: float,
                *, open_box: bool = False):
    """Liang-Barsky clipping of the segment (x0, y0)-(x1, y1) against the box [xmin, xmax] x [ymin, ymax].

    Returns the parameter interval ``(t0, t1)``, ``0 <= t0 <= t1 <= 1``, of the part inside the box, or
    ``None`` when nothing is inside.  ``open_box``: a segment lying on a boundary line (parallel to it)
    counts as outside; with ``t0 < t1`` the caller then asks for the open box."""
    t0, t1 = 0.0, 1.0
    dx, dy = x1 - x0, y1 - y0
    for pk, qk in ((-dx, x0 - xmin), (dx, xmax - x0), (-dy, y0 - ymin), (dy, ymax - y0)):
        if pk == 0.0:
            if qk < 0.0 or (open_box and qk <= 0.0):
                return None
        else:
            t = qk / pk
            if pk < 0:
                t0 = max(t0, t)
            else:
                t1 = min(t1, t)
    if t0 > t1:
        return None
    return t0, t1
