"""Shape distances for checking results against ground truth."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree


def _xy(z) -> np.ndarray:
    if isinstance(z, (list, tuple)):
        z = np.concatenate([np.asarray(c, dtype=complex).ravel() for c in z])
    z = np.asarray(z, dtype=complex).ravel()
    return np.column_stack([z.real, z.imag])


def densify(contours, samples: int = 4096):
    """Each closed outline resampled to ``samples`` points along its edges (list in, list out)."""
    from .contour import resample

    if not isinstance(contours, (list, tuple)):
        contours = [contours]
    return [resample(np.asarray(c, dtype=complex), samples) for c in contours]


def chamfer(a, b, samples: int = 4096) -> float:
    """Symmetric chamfer distance: the mean of nearest-point distances both ways.

    Both sides are first resampled densely along their edges, so that the spacing of the given
    vertices does not count as error.

    Parameters
    ----------
    a, b : complex ndarray (M,), or list of them
        Closed outlines (a list holds all contours of one shape).
    samples : int
        Points per contour after resampling.
    """
    pa, pb = _xy(densify(a, samples)), _xy(densify(b, samples))
    da, _ = cKDTree(pb).query(pa)
    db, _ = cKDTree(pa).query(pb)
    return 0.5 * (float(da.mean()) + float(db.mean()))


def bbox_diagonal(z: np.ndarray) -> float:
    """Length of the bounding-box diagonal of the points ``z``."""
    p = _xy(z)
    return float(np.hypot(*(p.max(0) - p.min(0))))


def chamfer_percent(result, truth, samples: int = 4096) -> float:
    """:func:`chamfer` as a percentage of the true shape's bounding-box diagonal."""
    return 100.0 * chamfer(result, truth, samples) / bbox_diagonal(truth)
