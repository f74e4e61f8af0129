"""Travelling granular front of depth-averaged mu(I) friction.

A front that moves at a constant speed ``u0`` over a uniform flow of depth
``h_inf`` has ``dh/dx = tan(theta) - mu(h)`` with ``mu = mu_s + Delta_mu /
(1 + I_0 / I)`` and ``I`` proportional to ``u0 / h^{3/2}`` (Pouliquen 1999,
Phys. Fluids 11:1956). With ``H = h / h_inf``, ``X = x (tan(theta) - mu_s) /
h_inf`` (front at ``X = 0``, flow towards ``+X``) and ``d = (tan(theta) -
mu_s) / Delta_mu``::

    dH/dX = 1 - 1 / (d + H^{3/2} (1 - d))

Splitting the integrand as ``1 + 1 / ((1 - d) (H^{3/2} - 1))`` and the
second part in partial fractions of ``s = sqrt(H)`` gives the closed form of
:func:`front_distance`.
"""

import numpy as np


def front_slope(thickness_ratio, d):
    """``dH/dX`` of the front at ``H = thickness_ratio``."""
    return 1.0 - 1.0 / (d + np.asarray(thickness_ratio) ** 1.5 * (1.0 - d))


def front_distance(thickness_ratio, d):
    """``X(H) - X(0)``: where the front reaches ``H = h / h_inf``, for ``0 <= H < 1``.

    Examples
    --------
    >>> round(float(front_distance(0.5, 0.3)), 5)
    -0.34562
    """
    h = np.asarray(thickness_ratio, dtype=float)
    return _antiderivative(h, d) - _antiderivative(np.zeros_like(h), d)


def _antiderivative(h, d):
    s = np.sqrt(h)
    return (
        (d - 1.0) * h
        - (2.0 / 3.0) * np.log(1.0 - s)
        + (1.0 / 3.0) * np.log(h + s + 1.0)
        - (2.0 / np.sqrt(3.0)) * np.arctan((2.0 * s + 1.0) / np.sqrt(3.0))
    ) / (d - 1.0)


def front_distance_by_quadrature(thickness_ratio, d, points=64):
    """``X(H) - X(0)`` as ``int_0^H dH' / (dH/dX)``, by Gauss-Legendre in ``sqrt(H')``.

    The substitution ``H' = s^2`` makes the integrand ``2 s / (dH/dX)``
    smooth on ``[0, sqrt(H)]``, so a few dozen points reach round-off for
    ``H`` not too close to 1.
    """
    nodes, weights = np.polynomial.legendre.leggauss(points)
    top = np.sqrt(float(thickness_ratio))
    s = 0.5 * top * (nodes + 1.0)
    return 0.5 * top * np.sum(weights * 2.0 * s / front_slope(s**2, d))
