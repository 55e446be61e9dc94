"""Replaying captured motion (paper section 3.3): the target keys under a frame's similarity and
band weights, and the fitted source model of each frame."""

from __future__ import annotations

import numpy as np

from .bands import band_index, blend
from .fourier import shift
from .weights import Fit


def retarget(target_keys: np.ndarray, fit: Fit) -> np.ndarray:
    """Replay captured motion on registered target keys (paper section 3.3).

    ``out(w) = sum_i W[band(w), i] * s_i * T_i(w)`` for ``w != 0``, and the mean
    ``sum_i W[0, i] * (s_i * T_i(0) + t_i)``: a target key drawn where its source key is drawn
    moves exactly as the source moves.

    Parameters
    ----------
    target_keys : complex ndarray, shape (K, P, N)
        Registered descriptors of the target's P contours in each of the K keys.
    fit : Fit

    Returns
    -------
    complex ndarray, shape (F, P, N)
        Target descriptors per frame.
    """
    t_keys = np.asarray(target_keys, dtype=complex)
    n = t_keys.shape[-1]
    if n != 2 * fit.band_edges[-1]:
        raise ValueError(f"target has {n} samples per contour, the motion was captured with {2 * fit.band_edges[-1]}")
    bidx = band_index(n, fit.band_edges)
    posed = fit.scale[:, :, None, None] * t_keys[None]  # (F, K, P, N)
    out = np.einsum("fwk,fkpw->fpw", fit.weights[:, np.maximum(bidx, 0), :], posed)
    w0 = fit.weights[:, 0, :]
    out[..., 0] += np.einsum("fk,fk->f", w0, fit.translation)[:, None]
    return out


def model_contours(keys: np.ndarray, fit: Fit) -> np.ndarray:
    """The fitted source model of each frame, as descriptors in frame coordinates.

    Parameters
    ----------
    keys : complex ndarray, shape (K, N) or (K, P, N)
        Registered source key descriptors.
    fit : Fit

    Returns
    -------
    complex ndarray, shape (F, N) or (F, P, N), like ``keys``
    """
    n = keys.shape[-1]
    bidx = band_index(n, fit.band_edges) if len(fit.band_edges) > 1 else np.where(band_index(n, (n // 2,)) >= 0, 0, -1)
    if fit.part_shift is not None:
        k3 = keys if keys.ndim == 3 else keys[:, None, :]
        b = blend(k3, fit.weights, bidx)  # (F, P, N), means blended with the first band
        s = fit.scale[:, 0]
        model = s[:, None, None] * shift(b, fit.part_shift)
        model[..., 0] += fit.translation[:, :1]
        return model if keys.ndim == 3 else model[:, 0]
    kc = keys.copy()
    kc[:, 0] = 0
    posed = fit.scale[..., None] * shift(kc[None], fit.shift)
    model = blend(posed, fit.weights, bidx, per_frame=True)
    model[:, 0] = np.einsum("fk,fk->f", fit.weights[:, 0], fit.scale * keys[None, :, 0] + fit.translation)
    return model
