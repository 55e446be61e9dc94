"""Cubic Béziers from band-limited contours.

A contour's Fourier series gives exact positions and tangents at any parameter, so each segment
is the cubic Hermite interpolant between two parameters: end points on the curve, end tangents
the series' own. The number of equal segments is the least, from a fixed ladder, whose worst
deviation (over every contour given) is within a tolerance; every contour of a batch then has
the same command structure, as an animation of ``d`` needs.
"""

from __future__ import annotations

import numpy as np

from .fourier import frequencies

#: Segment counts tried, in order (all even, so an out-and-back open path cuts at a knot).
LADDER = (4, 6, 8, 12, 16, 24, 32, 48, 64, 96, 128, 192, 256)


def evaluate(a: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Points and derivatives of the Fourier series at parameters ``u`` (turns).

    Parameters
    ----------
    a : complex ndarray, shape (..., N)
        Descriptors (``fft(z) / N``).
    u : ndarray, shape (M,)
        Parameters in turns; ``u = k / N`` is sample ``k``.

    Returns
    -------
    z, dz : complex ndarrays, shape (..., M)
        ``z(u)`` and ``dz/du``. The Nyquist term is split evenly between ``+-N/2``.
    """
    a = np.asarray(a, dtype=complex)
    n = a.shape[-1]
    w = frequencies(n).astype(float)
    coef = a.copy()
    if n % 2 == 0:
        # split the Nyquist term between +N/2 and -N/2 so that the series is smooth between samples
        nyq = coef[..., n // 2].copy()
        coef[..., n // 2] = nyq / 2
        coef = np.concatenate([coef, (nyq / 2)[..., None]], axis=-1)
        w = np.append(w, n / 2)
    e = np.exp(2j * np.pi * np.outer(w, u))  # (N', M)
    return coef @ e, coef @ (2j * np.pi * w[:, None] * e)


def hermite(a: np.ndarray, segments: int) -> np.ndarray:
    """Control points of ``segments`` equal cubic Hermite segments of each closed contour.

    Parameters
    ----------
    a : complex ndarray, shape (..., N)
    segments : int

    Returns
    -------
    complex ndarray, shape (..., segments, 4)
        ``P0, P1, P2, P3`` of each segment; segment ``i`` runs from ``u = i/S`` to ``(i+1)/S``.
    """
    u = np.arange(segments + 1) / segments
    z, dz = evaluate(a, u)
    h = 1.0 / segments
    p0, p3 = z[..., :-1], z[..., 1:]
    p1 = p0 + dz[..., :-1] * h / 3
    p2 = p3 - dz[..., 1:] * h / 3
    return np.stack([p0, p1, p2, p3], axis=-1)


def bezier_points(ctrl: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Points of cubic Béziers (``ctrl`` (..., 4)) at local parameters ``tau`` (M,): (..., M)."""
    t = np.asarray(tau)[:, None]
    basis = np.hstack([(1 - t) ** 3, 3 * t * (1 - t) ** 2, 3 * t**2 * (1 - t), t**3])  # (M, 4)
    return ctrl @ basis.T


def deviation(a: np.ndarray, segments: int, probes: int = 4) -> np.ndarray:
    """Worst distance between each contour and its Hermite Béziers, at interior probes.

    Returns
    -------
    ndarray, shape (...)
    """
    ctrl = hermite(a, segments)
    tau = np.arange(1, probes + 1) / (probes + 1)
    approx = bezier_points(ctrl, tau)  # (..., S, probes)
    u = (np.arange(segments)[:, None] + tau[None, :]).ravel() / segments
    exact, _ = evaluate(a, u)
    exact = exact.reshape(approx.shape)
    return np.max(np.abs(approx - exact), axis=(-1, -2))


def segments_for(a: np.ndarray, tolerance: float, at_least: int = 0) -> int:
    """The least segment count in :data:`LADDER`, not below ``at_least``, within ``tolerance``
    for every contour of ``a`` (the largest count if none is)."""
    flat = np.asarray(a).reshape(-1, np.asarray(a).shape[-1])
    for s in LADDER:
        if s >= at_least and np.all(deviation(flat, s) <= tolerance):
            return s
    return LADDER[-1]
