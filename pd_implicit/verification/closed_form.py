"""Closed-form plate solutions the suite and the tests compare against (each with its source)."""
from __future__ import annotations

import math

import numpy as np

__all__ = ["kirsch_stress_yy", "kirsch_u", "navier_mindlin", "navier_mindlin_local"]


def navier_mindlin(x, y, a: float, b: float, h: float, *, E: float, nu: float, p: float = 1.0,
                   ks: float = 5.0 / 6.0, terms: int = 201) -> np.ndarray:
    """Deflection of a simply supported a x b rectangle under uniform pressure ``p``, centred at the origin.

    Kirchhoff: Navier's series w_K = 16 p / (pi^6 D) sum_{m,n odd} sin(m pi X/a) sin(n pi Y/b) /
    (m n (m^2/a^2 + n^2/b^2)^2) (Timoshenko & Woinowsky-Krieger, sec. 28, eq. 133), X = x + a/2, Y = y + b/2,
    D = E h^3 / (12 (1 - nu^2)). Mindlin: w_M = w_K + M_K / (k_s G h) with the Marcus moment
    M_K = (M_xx + M_yy) / (1 + nu) = -D lap w_K = 16 p / pi^4 sum sin sin / (m n (m^2/a^2 + n^2/b^2))
    (Wang, Reddy & Lee 2000, ch. 6: exact for simply supported polygonal plates, hard supports).
    ``terms`` odd wave numbers per direction up to it: at 201 the centre value is converged to < 1e-5."""
    x, y = np.atleast_1d(np.asarray(x, float)), np.atleast_1d(np.asarray(y, float))
    D, G = E * h**3 / (12 * (1 - nu**2)), E / (2 * (1 + nu))
    k = np.arange(1, terms + 1, 2, dtype=float)
    sx = np.sin(np.pi * np.outer(x + a / 2, k) / a) / k            # (N, K)
    sy = np.sin(np.pi * np.outer(y + b / 2, k) / b) / k
    q = (k[:, None] / a) ** 2 + (k[None, :] / b) ** 2              # (K, K)
    wk = 16 * p / (np.pi**6 * D) * np.einsum("im,mn,in->i", sx, 1.0 / q**2, sy)
    mk = 16 * p / np.pi**4 * np.einsum("im,mn,in->i", sx, 1.0 / q, sy)
    return wk + mk / (ks * G * h)


def navier_mindlin_local(x, y, a: float, b: float, h: float, *, E: float, nu: float, load: str, value: float = 1.0,
                         at=(0.0, 0.0), patch=(0.0, 0.0), ks: float = 5.0 / 6.0, terms: int = 401) -> np.ndarray:
    """The same simply supported rectangle under a local load (Timoshenko & Woinowsky-Krieger sec. 30, the load
    expanded in the plate's modes sin(m pi X/a) sin(n pi Y/b), all m, n): ``load = "patch"`` a uniform pressure
    ``value`` on the rectangle of sides ``patch`` centred at ``at``, q_mn = 16 p / (pi^2 m n) sin(m pi xi/a)
    sin(n pi eta/b) sin(m pi u/(2a)) sin(n pi v/(2b)); ``load = "point"`` a force ``value`` at ``at``,
    q_mn = 4 P / (a b) sin(m pi xi/a) sin(n pi eta/b) (xi, eta: the place in corner coordinates). Kirchhoff
    w_mn = q_mn / (D pi^4 k^4), k^2 = m^2/a^2 + n^2/b^2; Mindlin adds the Marcus-moment term q_mn / (k_s G h
    pi^2 k^2) (exact for simply supported polygonal plates). Under a point force the Mindlin series diverges
    (logarithmically) at the force itself: evaluate it away from the force."""
    x, y = np.atleast_1d(np.asarray(x, float)), np.atleast_1d(np.asarray(y, float))
    D, G = E * h**3 / (12 * (1 - nu**2)), E / (2 * (1 + nu))
    k = np.arange(1, terms + 1, dtype=float)
    xi, eta = at[0] + a / 2, at[1] + b / 2
    if load == "patch":
        qm = np.sin(k * np.pi * xi / a) * np.sin(k * np.pi * patch[0] / (2 * a)) / k
        qn = np.sin(k * np.pi * eta / b) * np.sin(k * np.pi * patch[1] / (2 * b)) / k
        q = 16 * value / np.pi**2 * np.outer(qm, qn)
    elif load == "point":
        q = 4 * value / (a * b) * np.outer(np.sin(k * np.pi * xi / a), np.sin(k * np.pi * eta / b))
    else:
        raise ValueError(f"load must be 'patch' or 'point', got {load!r}")
    k2 = (k[:, None] / a) ** 2 + (k[None, :] / b) ** 2
    coef = q / (D * np.pi**4 * k2**2) + q / (ks * G * h * np.pi**2 * k2)
    sx = np.sin(np.pi * np.outer(x + a / 2, k) / a)
    sy = np.sin(np.pi * np.outer(y + b / 2, k) / b)
    return np.einsum("im,mn,in->i", sx, coef, sy)


def kirsch_u(x, y, E=1000.0, nu=0.3, s=1.0, R=1.0):
    """Kirsch displacement (ux, uy) around a hole of radius R in an infinite plate under tension s along y, plane
    stress (Kirsch 1898; e.g. Barber, Elasticity, ch. 8: the x-tension formula in the frame turned by 90 deg)."""
    G, kap = E / (2 * (1 + nu)), (3 - nu) / (1 + nu)
    r, th = math.hypot(x, y), math.atan2(y, x)
    t2 = th - math.pi / 2
    ur = s / (8 * G * r) * ((kap - 1) * r**2 + 2 * R**2 + 2 * math.cos(2 * t2) * (r**2 + R**2 * (kap + 1) - R**4 / r**2))
    ut = -s / (4 * G * r) * math.sin(2 * t2) * (r**2 + R**2 * (kap - 1) + R**4 / r**2)
    return ur * math.cos(th) - ut * math.sin(th), ur * math.sin(th) + ut * math.cos(th)


def kirsch_stress_yy(x, y, s=1.0, R=1.0):
    """Kirsch's sigma_yy at (x, y) for tension s along y around a hole of radius R (Timoshenko & Goodier sec. 35:
    the x-tension polar stresses in the frame turned by 90 degrees); 3 s on the rim at y = 0."""
    r, t = math.hypot(x, y), math.atan2(y, x) - math.pi / 2
    srr = s / 2 * (1 - R**2 / r**2) + s / 2 * (1 - 4 * R**2 / r**2 + 3 * R**4 / r**4) * math.cos(2 * t)
    stt = s / 2 * (1 + R**2 / r**2) - s / 2 * (1 + 3 * R**4 / r**4) * math.cos(2 * t)
    srt = -s / 2 * (1 + 2 * R**2 / r**2 - 3 * R**4 / r**4) * math.sin(2 * t)
    c, sn = math.cos(t), math.sin(t)
    return srr * c * c + stt * sn * sn - 2 * srt * sn * c
