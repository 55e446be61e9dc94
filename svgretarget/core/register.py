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



def _nearest_upright(ref: np.ndarray, key: np.ndarray, max_turn: float, refine: int = 3) -> tuple[complex, complex, float]:
    """The similarity of ``key`` onto ``ref`` at the best fit nearest no rotation: from the start
    point that fits best unturned, uphill over whole samples on ``|c(m)|`` to its local peak, then
    Newton steps below a sample; a peak turned more than ``max_turn`` (radians) is not taken, the
    fit with the rotation held at 0 is. Returns ``(scale, translation, residual)``."""
    from .fourier import _newton_step, series_derivatives, shift_candidates

    n = ref.shape[-1]
    v, s = ref.copy(), key.copy()
    v[0] = s[0] = 0
    p = np.conj(v) * s
    m0, _ = shift_candidates(p, 1, mode="real", iterations=0)
    score = np.abs(np.fft.ifft(p, norm="forward"))  # |c(m)| at every integer shift
    m = int(round(float(m0[0]))) % n
    while True:  # a peak of a finite periodic sequence: the climb ends
        up = max((m - 1) % n, (m + 1) % n, key=lambda j: score[j])
        if score[up] <= score[m]:
            break
        m = up
    m = float(m - n if m >= n / 2 else m)
    mm = np.array([m])
    for _ in range(refine):
        c, c1, c2 = series_derivatives(p[None], mm)
        mm = mm + _newton_step(c, c1, c2, "abs")
    c, _, _ = series_derivatives(p[None], mm)
    c = complex(c[0])
    e_key = float(np.sum(np.abs(s) ** 2))
    e_ref = float(np.sum(np.abs(v) ** 2))
    if abs(np.angle(np.conj(c))) > max_turn:  # not a turn of one pose: no rotation, the unturned fit
        m0 = np.asarray(m0, dtype=float)
        for _ in range(refine):
            c0, c1, c2 = series_derivatives(p[None], m0)
            m0 = m0 + _newton_step(c0, c1, c2, "real")
        c = complex(max(float(series_derivatives(p[None], m0)[0][0].real), 0.0))
    scale = np.conj(c) / e_key
    return scale, ref[0] - scale * key[0], max(0.0, 1.0 - abs(c) ** 2 / (e_key * e_ref))


#: The largest turn between key frames :func:`align_similarity` takes from the fit (radians).
MAX_TURN = np.pi / 4


def align_similarity(main: np.ndarray, max_turn: float = MAX_TURN) -> tuple[np.ndarray, np.ndarray]:
    """The similarity ``z -> s * z + t`` that maps each key's main outline onto the first key's:
    keys taken from frames of a clip, each in its own frame's orientation and size, brought into
    the first's, as drawn key poses are.

    The fit is the capture's own (least squares on the descriptors over the start point, no point
    correspondence), but not its global best: two poses of one character may match best with one
    limb over another (a near-symmetric outline fits almost as well turned by half a turn, four
    limbs by a quarter), so the fit taken is the local best nearest no rotation: of rival fits,
    the smaller rotation. Past ``max_turn`` that peak is not a turn of one pose but one shape
    matched to another turned (a squashed bean's width to a stretched one's height), and the
    key is only scaled and moved, its rotation held at 0.

    Parameters
    ----------
    main : complex ndarray, shape (K, N)
        Descriptors of each key's main outline, the first the reference.
    max_turn : float
        The largest rotation taken from the fit, radians.

    Returns
    -------
    scale : complex ndarray, shape (K,)
        Rotation and scale (1 for the first key).
    translation : complex ndarray, shape (K,)
    """
    main = np.asarray(main, dtype=complex)
    k = main.shape[0]
    scale = np.ones(k, dtype=complex)
    translation = np.zeros(k, dtype=complex)
    for i in range(1, k):
        scale[i], translation[i], _ = _nearest_upright(main[0], main[i], max_turn)
    return scale, translation


def apply_similarity(desc: np.ndarray, scale, translation) -> np.ndarray:
    """Descriptors (K, ..., N) of each key's outlines moved by its similarity ``z -> s * z + t``
    (the mean, term 0, is the only one translated)."""
    desc = np.asarray(desc, dtype=complex)
    shape = (-1,) + (1,) * (desc.ndim - 1)
    out = desc * np.reshape(scale, shape)
    out[..., 0] += np.reshape(translation, shape[:-1])
    return out
