"""Key registration: put the K keys of one character in one parametrisation (start point only)."""

from __future__ import annotations

import numpy as np

from .fourier import best_shift, shift


def register_keys(a: np.ndarray, reference: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Shift each key's start point onto the reference key's, with no rotation or scale.

    Key poses of one character are drawn in one orientation, so a rotation between them would
    only trade shape change for a spurious turn; the shift alone is searched (all shifts at once by
    FFT cross-correlation, then refined to a fraction of a sample).

    Parameters
    ----------
    a : complex ndarray, shape (K, N)
        Descriptors of the keys, all oriented the same way.
    reference : int
        Index of the key the others are aligned to.

    Returns
    -------
    registered : complex ndarray, shape (K, N)
    shifts : ndarray, shape (K,)
        Samples each key was shifted by (``0`` for the reference).
    """
    a = np.asarray(a, dtype=complex)
    ref = a[reference].copy()
    ref[0] = 0
    centred = a.copy()
    centred[:, 0] = 0
    m, _ = best_shift(np.conj(ref)[None, :] * centred, mode="real")
    m[reference] = 0.0
    return shift(a, m), m
