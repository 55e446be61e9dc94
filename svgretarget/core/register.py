"""Key registration: put the K keys of one character in one parametrisation (start point only)."""

from __future__ import annotations

import numpy as np

from .fourier import best_shift, frequencies, shift


def register_keys(a: np.ndarray, reference: int = 0, emphasis: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    """Shift each key's start point onto the reference key's, with no rotation or scale.

    Key poses of one character are drawn in one orientation, so a rotation between them would
    only trade shape change for a spurious turn; the shift alone is searched (all shifts at once by
    FFT cross-correlation, then refined to a fraction of a sample). The correlation weighs each
    frequency by ``1/|w|**emphasis``: the coarse shape fixes the correspondence, and fine detail
    that differs between poses (a limb of another length) does not pull it.

    Parameters
    ----------
    a : complex ndarray, shape (K, N)
        Descriptors of the keys, all oriented the same way.
    reference : int
        Index of the key the others are aligned to.
    emphasis : float
        ``0`` weighs all frequencies alike (plain least squares on the samples).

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
    weight = 1.0 / np.maximum(np.abs(frequencies(a.shape[-1])), 1.0) ** emphasis
    m, _ = best_shift(np.conj(ref)[None, :] * centred * weight, mode="real")
    m[reference] = 0.0
    return shift(a, m), m
