"""Contours: signed area, orientation, and arc-length resampling of dense polylines."""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np


def signed_area(z: np.ndarray) -> np.ndarray:
    """Signed area of closed polygons (shoelace formula).

    Parameters
    ----------
    z : complex ndarray, shape (..., M)
        Vertices; the polygon closes from the last vertex back to the first.

    Returns
    -------
    ndarray, shape (...)
        Positive when the vertices run counter-clockwise in a y-up frame (clockwise on screen in
        SVG's y-down user space).
    """
    z = np.asarray(z)
    zn = np.roll(z, -1, axis=-1)
    return 0.5 * np.sum(z.real * zn.imag - zn.real * z.imag, axis=-1)


def orient(z: np.ndarray) -> np.ndarray:
    """Return the polygon running the positive way (``signed_area >= 0``), keeping its start point.

    Parameters
    ----------
    z : complex ndarray, shape (M,)
    """
    z = np.asarray(z, dtype=complex)
    if signed_area(z) < 0:
        return np.roll(z[::-1], 1)
    return z


def perimeter(z: np.ndarray) -> float:
    """Length of the closed polygon ``z`` (shape ``(M,)``)."""
    return float(np.sum(np.abs(np.diff(np.append(z, z[:1])))))


def arc_fraction(z: np.ndarray) -> np.ndarray:
    """Cumulative chord length of closed polygons as a fraction of their perimeter.

    Parameters
    ----------
    z : complex ndarray, shape (..., M)

    Returns
    -------
    ndarray, shape (..., M)
        ``0`` at the first vertex, increasing, below ``1``.
    """
    z = np.asarray(z)
    seg = np.abs(np.roll(z, -1, axis=-1) - z)
    cum = np.cumsum(seg, axis=-1)
    total = cum[..., -1:]
    out = np.concatenate([np.zeros_like(cum[..., :1]), cum[..., :-1]], axis=-1)
    return out / np.where(total > 0, total, 1.0)


def resample_at(points: np.ndarray, fractions: np.ndarray) -> np.ndarray:
    """Points of a closed polyline at given fractions of its perimeter (from its first vertex).

    Parameters
    ----------
    points : complex ndarray, shape (M,)
        Dense polyline, closed implicitly.
    fractions : ndarray, shape (N,)
        Arc-length positions in turns; taken modulo 1.

    Returns
    -------
    complex ndarray, shape (N,)
    """
    return _at(points, np.mod(np.asarray(fractions, dtype=float), 1.0))


def _at(points: np.ndarray, turns: np.ndarray) -> np.ndarray:
    """:func:`resample_at` of fractions already in [0, 1) (so not taken modulo 1 again).

    Parameters
    ----------
    points : complex ndarray, shape (M,)
    turns : ndarray, shape (N,)

    Returns
    -------
    complex ndarray, shape (N,)
    """
    pts = np.asarray(points, dtype=complex)
    m = pts.shape[0]
    closed = np.empty(m + 1, dtype=complex)
    closed[:m] = pts
    closed[m] = pts[0] if m else 0  # nothing to close: zero length below
    cum = np.empty(m + 1)  # chord lengths from the first vertex
    cum[0] = 0.0
    np.cumsum(np.abs(closed[1:] - closed[:-1]), out=cum[1:])
    length = cum[-1]
    if not np.isfinite(length) or length <= 0:
        raise ValueError("contour has zero length")
    s = turns * length
    return np.interp(s, cum, closed.real) + 1j * np.interp(s, cum, closed.imag)


@lru_cache(maxsize=None)
def _turns(n: int) -> np.ndarray:
    """``j / n`` for j < n, shape (n,), shared: read-only."""
    out = np.arange(n) / n
    out.flags.writeable = False
    return out


def resample(points: np.ndarray, n: int) -> np.ndarray:
    """Resample a closed polyline into ``n`` points equally spaced in arc length.

    Parameters
    ----------
    points : complex ndarray, shape (M,)
        Dense polyline, closed implicitly; the first sample is ``points[0]``.
    n : int
        Number of output samples.

    Returns
    -------
    complex ndarray, shape (n,)

    Examples
    --------
    >>> import numpy as np
    >>> square = np.array([0, 1, 1 + 1j, 1j])
    >>> resample(square, 8).round(3).tolist()
    [0j, (0.5+0j), (1+0j), (1+0.5j), (1+1j), (0.5+1j), 1j, 0.5j]
    """
    return _at(points, _turns(n))


def degenerate_reason(points: np.ndarray, rel_tol: float = 1e-9) -> str | None:
    """Why a closed polyline cannot be a contour, or ``None`` when it can.

    Parameters
    ----------
    points : complex ndarray, shape (M,)
    """
    pts = np.asarray(points, dtype=complex)
    if pts.size == 0:
        return "it has no points"
    with np.errstate(invalid="ignore"):  # a NaN or infinity is told below, as one
        rel = pts - pts[0]
    dist = np.abs(rel)
    i = int(np.argmax(dist))
    span = float(dist[i])
    # a NaN or infinity in the points makes the largest distance one (so may an overflow)
    if not math.isfinite(span) and not np.all(np.isfinite(pts)):
        return "it has NaN or infinite coordinates"
    if span == 0.0:
        return "it is a single point (zero length)"
    # distance of every point from the line through the first point and the farthest one
    far = rel[i]
    off = np.abs((rel * np.conj(far / abs(far))).imag)
    if float(np.max(off)) <= rel_tol * span:
        return "all its points lie on one line (zero area)"
    return None
