"""Closed-form plate solutions the suite and the tests compare against (each with its source)."""
from __future__ import annotations

import numpy as np

__all__ = ["navier_mindlin"]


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
