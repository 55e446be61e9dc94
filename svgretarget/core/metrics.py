"""Shape distances for checking results against ground truth."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree


def _xy(z: np.ndarray) -> np.ndarray:
    z = np.asarray(z, dtype=complex).ravel()
    return np.column_stack([z.real, z.imag])


def chamfer(a: np.ndarray, b: np.ndarray) -> float:
    """Symmetric chamfer distance: the mean of nearest-point distances both ways.

    Parameters
    ----------
    a, b : complex ndarray, shape (M,) and (L,)
        Densely sampled outlines (all of a shape's contours may be concatenated).
    """
    pa, pb = _xy(a), _xy(b)
    da, _ = cKDTree(pb).query(pa)
    db, _ = cKDTree(pa).query(pb)
    return 0.5 * (float(da.mean()) + float(db.mean()))


def bbox_diagonal(z: np.ndarray) -> float:
    """Length of the bounding-box diagonal of the points ``z``."""
    p = _xy(z)
    return float(np.hypot(*(p.max(0) - p.min(0))))


def chamfer_percent(result: np.ndarray, truth: np.ndarray) -> float:
    """:func:`chamfer` as a percentage of the true shape's bounding-box diagonal."""
    return 100.0 * chamfer(result, truth) / bbox_diagonal(truth)
