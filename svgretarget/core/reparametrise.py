"""Resampling frames along an outline: evenly by the arc length of their own low-passed outline
(respacing), or with the arc-length spacing of their fitted model (re-parametrisation)."""

from __future__ import annotations

import numpy as np


def reparametrise_series(frames: np.ndarray, model: np.ndarray | None, cutoff: int | None = None,
                         oversample: int = 4) -> np.ndarray:
    """Resample frames, given as descriptors, with the arc-length spacing of their fitted model
    (``model=None``: evenly, by the arc length of the frame's own low-passed outline).

    Arc length is measured on the frame's series low-passed to ``|w| <= cutoff`` (default
    ``N/4``), so that noise on the outline does not bend the new spacing; the new samples are
    taken from the full series.

    Parameters
    ----------
    frames : complex ndarray, shape (F, N)
        Frame descriptors (from samples equally spaced in arc length).
    model : complex ndarray, shape (F, N), or None
        Fitted model contours in frame coordinates and parametrisation. None: the new samples
        are evenly spaced along the low-passed outline, so that noise, which lengthens an
        outline where it wiggles, does not bend the spacing.

    Returns
    -------
    complex ndarray, shape (F, N)
        New frame samples.
    """
    from .contour import arc_fraction
    from .fourier import contour, frequencies

    f, n = frames.shape
    cutoff = n // 4 if cutoff is None else cutoff
    low = np.where(np.abs(frequencies(n)) <= cutoff, frames, 0)
    m = n * oversample
    both = contour(np.concatenate([low, frames]), m)  # (2F, M): one inverse FFT for the two
    frac_low = arc_fraction(both[:f])  # smooth arc fraction at u = j / M
    dense = both[f:]
    # where the model's samples fall, (F, N); or evenly along the smooth outline
    target = arc_fraction(model) if model is not None else np.broadcast_to(np.arange(n) / n, (f, n))
    # one np.interp for all frames: row i is moved to [2i, 2i + 1], so the rows cannot mix
    offset = 2.0 * np.arange(f)[:, None]
    frac = np.concatenate([frac_low, np.ones((f, 1))], axis=1) + offset
    grid = np.broadcast_to(np.arange(m + 1) / m, (f, m + 1))
    ui = np.interp((target + offset).ravel(), frac.ravel(), grid.ravel()).reshape(f, n)
    # linear interpolation between the dense samples, which are equally spaced in u
    pos = ui * m
    j = np.minimum(pos.astype(int), m - 1)
    t = pos - j
    closed = np.concatenate([dense, dense[:, :1]], axis=1)
    lo = np.take_along_axis(closed, j, 1)
    return lo + t * (np.take_along_axis(closed, j + 1, 1) - lo)
