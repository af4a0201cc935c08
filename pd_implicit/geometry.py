"""Plane geometry shared by the scene checks, the discretization, the loads and the export (numpy only):
segment clipping, and the regions of holes and patch loads."""
from __future__ import annotations

import math as _math

import numpy as _np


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


# ------------------------------------------------------------------ regions (holes, load regions)
#: region shape codes of :meth:`Region.encode` (the discretization's kernels read them)
SHAPE_CODE = {"circle": 0, "ellipse": 0, "rectangle": 1, "polygon": 1}


def segment_distance(x, y, a, b) -> _np.ndarray:
    """Distance of points (x, y) to the closed segment a-b."""
    x, y = _np.asarray(x, float), _np.asarray(y, float)
    ex, ey = b[0] - a[0], b[1] - a[1]
    t = _np.clip(((x - a[0]) * ex + (y - a[1]) * ey) / max(ex * ex + ey * ey, 1e-300), 0.0, 1.0)
    return _np.hypot(x - a[0] - t * ex, y - a[1] - t * ey)


class Region:
    """A closed plane region: ``circle`` (center, radius), ``ellipse`` (center, semi_axes, angle in degrees
    from +x, counter-clockwise), ``rectangle`` (min, max corners) or ``polygon`` (vertices, either
    orientation, not self-intersecting). Circles are ellipses and rectangles polygons internally."""

    def __init__(self, shape: str, *, center=(0.0, 0.0), radius=None, semi_axes=None, angle=0.0,
                 vertices=None, lo=None, hi=None):
        self.shape = shape
        if shape in ("circle", "ellipse"):
            a, b = (radius, radius) if shape == "circle" else semi_axes
            self.center = (float(center[0]), float(center[1]))
            self.axes = (float(a), float(b))
            self.angle = float(angle) if shape == "ellipse" else 0.0
            self.vertices = None
        else:
            if shape == "rectangle":
                vertices = [(lo[0], lo[1]), (hi[0], lo[1]), (hi[0], hi[1]), (lo[0], hi[1])]
            self.vertices = _np.array(vertices, dtype=float).reshape(-1, 2)
            self.center = tuple(self.vertices.mean(axis=0))
            self.axes = None
            self.angle = 0.0

    def __repr__(self) -> str:
        if self.is_ellipse:
            return f"Region({self.shape!r}, center={self.center}, axes={self.axes}, angle={self.angle})"
        return f"Region({self.shape!r}, vertices={self.vertices.tolist()})"

    # -------------------------------------------------------------- queries
    @property
    def is_ellipse(self) -> bool:
        return self.vertices is None

    def contains(self, x, y, *, closed: bool = False) -> _np.ndarray:
        """Points strictly inside (``closed``: or on the outline, to round-off)."""
        x, y = _np.asarray(x, float), _np.asarray(y, float)
        if self.is_ellipse:
            u, v = self._local(x, y)
            r2 = u * u + v * v
            return r2 <= 1.0 + 1e-12 if closed else r2 < 1.0 - 1e-12
        inside = _np.zeros(x.shape, dtype=bool)
        vx, vy = self.vertices[:, 0], self.vertices[:, 1]
        n = len(vx)
        for k in range(n):                       # even-odd rule
            x0, y0, x1, y1 = vx[k], vy[k], vx[(k + 1) % n], vy[(k + 1) % n]
            cross = (y0 > y) != (y1 > y)
            with _np.errstate(divide="ignore", invalid="ignore"):
                xi = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
            inside ^= cross & (x < xi)
        if closed:
            inside |= self.distance_to_outline(x, y) <= 1e-12 * self.size
        return inside

    def _local(self, x, y):
        c, s = _math.cos(_math.radians(self.angle)), _math.sin(_math.radians(self.angle))
        dx, dy = x - self.center[0], y - self.center[1]
        return (dx * c + dy * s) / self.axes[0], (-dx * s + dy * c) / self.axes[1]

    @property
    def size(self) -> float:
        if self.is_ellipse:
            return max(self.axes)
        return float(_np.ptp(self.vertices, axis=0).max())

    def area(self) -> float:
        if self.is_ellipse:
            return _math.pi * self.axes[0] * self.axes[1]
        x, y = self.vertices[:, 0], self.vertices[:, 1]
        return 0.5 * abs(float(_np.dot(x, _np.roll(y, -1)) - _np.dot(y, _np.roll(x, -1))))

    def distance_to_outline(self, x, y) -> _np.ndarray:
        """Distance of points to the outline (exact for polygons and circles; for an ellipse the distance
        scaled by its smaller semi-axis, a bound good enough for naming and tolerances)."""
        x, y = _np.asarray(x, float), _np.asarray(y, float)
        if self.is_ellipse:
            u, v = self._local(x, y)
            return _np.abs(_np.hypot(u, v) - 1.0) * min(self.axes)
        d = _np.full(x.shape, _np.inf)
        v = self.vertices
        for k in range(len(v)):
            d = _np.minimum(d, segment_distance(x, y, v[k], v[(k + 1) % len(v)]))
        return d

    def rim_point(self, x, y):
        """A point of the outline near each (x, y) and the outline's unit tangent there (counter-clockwise
        about the region): arrays ``xb, yb, tx, ty``.  Circles and polygons: the nearest outline point
        (a polygon's nearest side; at a vertex the tangent of the side found first).  Ellipses: the radial
        projection in the ellipse's own unit-circle coordinates (the nearest point for a circle, within
        O(d^2) of it for a point at distance d from the outline)."""
        x, y = _np.asarray(x, float), _np.asarray(y, float)
        if self.is_ellipse:
            u, v = self._local(x, y)
            t = _np.arctan2(v, u)
            c, s = _math.cos(_math.radians(self.angle)), _math.sin(_math.radians(self.angle))
            a, b = self.axes
            lx, ly = a * _np.cos(t), b * _np.sin(t)
            gx, gy = -a * _np.sin(t), b * _np.cos(t)
            n = _np.hypot(gx, gy)
            return (self.center[0] + lx * c - ly * s, self.center[1] + lx * s + ly * c,
                    (gx * c - gy * s) / n, (gx * s + gy * c) / n)
        v = self.vertices
        if float(_np.dot(v[:, 0], _np.roll(v[:, 1], -1)) - _np.dot(v[:, 1], _np.roll(v[:, 0], -1))) < 0:
            v = v[::-1]                                    # counter-clockwise
        best = _np.full(x.shape, _np.inf)
        out = [_np.zeros(x.shape) for _ in range(4)]
        for k in range(len(v)):
            a, b = v[k], v[(k + 1) % len(v)]
            ex, ey = b[0] - a[0], b[1] - a[1]
            L = _math.hypot(ex, ey)
            t = _np.clip(((x - a[0]) * ex + (y - a[1]) * ey) / (L * L), 0.0, 1.0)
            px, py = a[0] + t * ex, a[1] + t * ey
            d = _np.hypot(x - px, y - py)
            sel = d < best
            best = _np.where(sel, d, best)
            for arr, val in zip(out, (px, py, ex / L + 0 * px, ey / L + 0 * px)):
                arr[sel] = val[sel]
        return tuple(out)

    def bounds(self):
        """(xmin, xmax, ymin, ymax) of the region."""
        if self.is_ellipse:
            c, s = _math.cos(_math.radians(self.angle)), _math.sin(_math.radians(self.angle))
            a, b = self.axes
            hx, hy = _math.hypot(a * c, b * s), _math.hypot(a * s, b * c)
            return (self.center[0] - hx, self.center[0] + hx, self.center[1] - hy, self.center[1] + hy)
        return (float(self.vertices[:, 0].min()), float(self.vertices[:, 0].max()),
                float(self.vertices[:, 1].min()), float(self.vertices[:, 1].max()))

    def mirrored(self, axis: str, at: float) -> "Region":
        """The mirror image across the line x = at (``axis="x"``) or y = at."""
        def m(p):
            return (2 * at - p[0], p[1]) if axis == "x" else (p[0], 2 * at - p[1])
        if self.is_ellipse:
            return Region("ellipse", center=m(self.center), semi_axes=self.axes, angle=-self.angle)
        return Region("polygon", vertices=[m(p) for p in self.vertices])

    def same_as(self, other: "Region", tol: float) -> bool:
        """The same point set (to ``tol``): ellipses by center, axes and orientation, polygons by vertex sets."""
        if self.is_ellipse != other.is_ellipse:
            return False
        if self.is_ellipse:
            if max(abs(self.center[0] - other.center[0]), abs(self.center[1] - other.center[1])) > tol:
                return False
            (a1, b1), (a2, b2) = self.axes, other.axes
            if abs(a1 - b1) <= tol and abs(a2 - b2) <= tol:        # circles: no orientation
                return abs(a1 - a2) <= tol
            d = (self.angle - other.angle) % 180.0
            if abs(a1 - a2) <= tol and abs(b1 - b2) <= tol and min(d, 180.0 - d) <= 1e-9:
                return True
            d = (self.angle - other.angle - 90.0) % 180.0
            return abs(a1 - b2) <= tol and abs(b1 - a2) <= tol and min(d, 180.0 - d) <= 1e-9
        p, q = self.vertices, other.vertices
        if len(p) != len(q):
            return False
        return all(_np.hypot(*(q - v).T).min() <= tol for v in p)

    def outline(self, n: int = 96) -> _np.ndarray:
        """The outline as a closed polyline (m + 1, 2): ellipses sampled at ``n`` points, polygons their vertices."""
        if self.is_ellipse:
            t = _np.linspace(0.0, 2 * _math.pi, n + 1)
            c, s = _math.cos(_math.radians(self.angle)), _math.sin(_math.radians(self.angle))
            a, b = self.axes
            x, y = a * _np.cos(t), b * _np.sin(t)
            return _np.column_stack([self.center[0] + x * c - y * s, self.center[1] + x * s + y * c])
        return _np.vstack([self.vertices, self.vertices[:1]])

    def encode(self):
        """(code, params (6,), vertices (m, 2)) for the kernels: code 0 ellipse with params (cx, cy, a, b,
        cos, sin); code 1 polygon (its vertices)."""
        if self.is_ellipse:
            c, s = _math.cos(_math.radians(self.angle)), _math.sin(_math.radians(self.angle))
            return 0, _np.array([*self.center, *self.axes, c, s]), _np.zeros((0, 2))
        return 1, _np.zeros(6), self.vertices


def encode_regions(regions):
    """Regions as flat arrays for the kernels: codes (n,), params (n, 6), vertex pointers (n + 1,), vertices."""
    codes, par, ptr, verts = [], [], [0], []
    for r in regions:
        c, p, v = r.encode()
        codes.append(c)
        par.append(p)
        verts.append(v)
        ptr.append(ptr[-1] + len(v))
    return (_np.array(codes, dtype=_np.int64), _np.array(par, dtype=float).reshape(-1, 6),
            _np.array(ptr, dtype=_np.int64), _np.concatenate(verts).reshape(-1, 2) if verts else _np.zeros((0, 2)))


def cell_coverage(region: Region, x, y, dx: float, sub: int = 8) -> _np.ndarray:
    """Fraction of each point's cell (side dx, centred on the point) inside the region, by ``sub x sub``
    sample points per cell (midpoint rule): the patch loads' weights."""
    x, y = _np.asarray(x, float), _np.asarray(y, float)
    out = _np.zeros(x.shape)
    xmin, xmax, ymin, ymax = region.bounds()
    near = (x + dx / 2 >= xmin) & (x - dx / 2 <= xmax) & (y + dx / 2 >= ymin) & (y - dx / 2 <= ymax)
    k = _np.flatnonzero(near)
    if k.size == 0:
        return out
    t = (_np.arange(sub) + 0.5) / sub - 0.5
    sx, sy = _np.meshgrid(t, t)
    px = x[k, None] + dx * sx.ravel()[None, :]
    py = y[k, None] + dx * sy.ravel()[None, :]
    out[k] = region.contains(px, py, closed=True).mean(axis=1)
    return out


def rim_segments(regions, box=None) -> tuple[_np.ndarray, _np.ndarray]:
    """The outlines of ``regions`` as segments (m, 4) and the index of the region of each (m,), the parts inside
    ``box`` = (xmin, xmax, ymin, ymax) only when given (a notch's rim stops at the plate's outline)."""
    seg, idx = [], []
    for k, r in enumerate(regions):
        o = r.outline()
        for (x0, y0), (x1, y1) in zip(o[:-1], o[1:]):
            if box is not None:
                t = clip_params(x0, y0, x1, y1, *box)
                if t is None or t[0] >= t[1]:
                    continue
                dx, dy = x1 - x0, y1 - y0
                x0, y0, x1, y1 = x0 + t[0] * dx, y0 + t[0] * dy, x0 + t[1] * dx, y0 + t[1] * dy
            seg.append((x0, y0, x1, y1))
            idx.append(k)
    return _np.array(seg, dtype=float).reshape(-1, 4), _np.array(idx, dtype=_np.int64)
