"""Fourier descriptors (paper eq. 11-12), cyclic shifts, and the best shift between two contours.

Convention: ``a(w) = fft(z)[w] / N``. Starting the contour ``m`` samples later, ``z'(k) = z(k + m)``,
multiplies ``a(w)`` by ``exp(+2j*pi*w*m/N)`` for the signed frequency ``w``; this holds for
fractional ``m`` when the contour is read as its band-limited Fourier series.
"""

from __future__ import annotations

import numpy as np


def frequencies(n: int) -> np.ndarray:
    """Signed integer frequencies of an ``n``-point DFT, in numpy's order (shape ``(n,)``)."""
    return np.fft.fftfreq(n, 1.0 / n)


def descriptors(z: np.ndarray) -> np.ndarray:
    """Fourier descriptors of sampled contours, ``fft(z) / N`` along the last axis (eq. 12).

    The scaling is the FFT's own (``norm="forward"``): one pass less, and the same bits when N
    is a power of two (a division by it is exact)."""
    z = np.asarray(z, dtype=complex)
    return np.fft.fft(z, axis=-1, norm="forward")


def contour(a: np.ndarray, n: int | None = None) -> np.ndarray:
    """Contour samples from descriptors, the inverse of :func:`descriptors`.

    Parameters
    ----------
    a : complex ndarray, shape (..., N)
    n : int, optional
        Number of output samples. More than ``N`` evaluates the same Fourier series more densely
        (zero padding); the Nyquist term is split evenly between ``+N/2`` and ``-N/2``.

    Returns
    -------
    complex ndarray, shape (..., n)
    """
    a = np.asarray(a, dtype=complex)
    big_n = a.shape[-1]
    if n is None or n == big_n:
        return np.fft.ifft(a, axis=-1, norm="forward")  # ifft(a) * N, as in descriptors
    if n < big_n:
        raise ValueError("contour(): n must be >= the number of descriptors")
    padded = np.zeros(a.shape[:-1] + (n,), dtype=complex)
    half = big_n // 2
    padded[..., : (big_n + 1) // 2] = a[..., : (big_n + 1) // 2]
    padded[..., n - half + (big_n % 2 == 0) :] = a[..., (big_n + 1) // 2 + (big_n % 2 == 0) :]
    if big_n % 2 == 0:
        padded[..., half] = a[..., half] / 2
        padded[..., n - half] = a[..., half] / 2
    return np.fft.ifft(padded, axis=-1, norm="forward")


def truncate(a: np.ndarray, n: int) -> np.ndarray:
    """The ``|w| < n/2`` part of descriptors, laid out as an ``n``-point DFT (``n`` even).

    Descriptors stay normalised by their own length, so ``contour(truncate(a, n))`` is the
    band-limited outline sampled at ``n`` points, and a shift of ``m`` samples of ``N`` is
    ``m * n / N`` samples of ``n``: a coarse copy on which rigid searches run faster.
    """
    a = np.asarray(a)
    big = a.shape[-1]
    if n >= big:
        return a
    half = n // 2
    out = np.zeros(a.shape[:-1] + (n,), dtype=complex)
    out[..., :half] = a[..., :half]
    out[..., half + 1:] = a[..., big - half + 1:]
    return out


def shift(a: np.ndarray, m: np.ndarray | float) -> np.ndarray:
    """Descriptors of the contour started ``m`` samples later (``z(k) -> z(k + m)``).

    Parameters
    ----------
    a : complex ndarray, shape (..., N)
    m : float or ndarray broadcastable to ``a.shape[:-1]``
    """
    a = np.asarray(a, dtype=complex)
    n = a.shape[-1]
    m = np.asarray(m, dtype=float)
    return a * _phasors(np.broadcast_to(m, np.broadcast_shapes(a.shape[:-1], m.shape)), n)


def trig_series(p: np.ndarray, m: np.ndarray) -> np.ndarray:
    """Evaluate ``c(m) = sum_w p(w) exp(2j*pi*w*m/N)`` with signed ``w`` at real ``m``.

    Parameters
    ----------
    p : complex ndarray, shape (..., N)
    m : ndarray, shape (...)
    """
    return np.einsum("...w,...w->...", p, _phasors(np.asarray(m, dtype=float), p.shape[-1]))


def best_shift(p: np.ndarray, mode: str = "abs", iterations: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """Maximise ``Re c(m)`` or ``|c(m)|`` over real shifts ``m`` (see :func:`trig_series`).

    All integer shifts are scored at once by one inverse FFT; the best is then refined by Newton's
    method on the trigonometric polynomial, to a fraction of a sample.

    Parameters
    ----------
    p : complex ndarray, shape (..., N)
        Cross-spectrum, e.g. ``conj(a_ref) * a``: then ``Re c(m)`` is ``<a_ref, shift(a, m)>``.
    mode : {"abs", "real"}
        ``"abs"`` when a complex scale (rotation and scale) is free, ``"real"`` when it is not.
    iterations : int
        Newton steps.

    Returns
    -------
    m : ndarray, shape (...)
        Best shift, in ``[-N/2 - 1, N/2 + 1)``.
    c : complex ndarray, shape (...)
        ``c(m)`` at the best shift.
    """
    m, c = shift_candidates(p, 1, mode, iterations)
    return m[..., 0], c[..., 0]


def shift_candidates(p: np.ndarray, count: int, mode: str = "abs", iterations: int = 3):
    """The ``count`` best local maxima of ``|c(m)|`` (or ``Re c(m)``), each refined.

    Several candidates matter where the score has rival peaks: a nearly symmetric outline fits a
    frame almost as well turned half way round.

    Returns
    -------
    m, c : ndarrays, shape (..., count)
        Best first. Where there are fewer peaks, the best is repeated.
    """
    return shift_searches(p, [(count, mode)], iterations)[0]


def shift_searches(p: np.ndarray, searches, iterations: int = 3) -> list:
    """:func:`shift_candidates` for several ``(count, mode)`` searches of one cross-spectrum.

    The searches share its inverse FFTs: the scores ``c(m)`` at every integer shift and, for the
    first Newton step, ``c'`` and ``c''`` there.

    Parameters
    ----------
    p : complex ndarray, shape (..., N)
    searches : sequence of (int, str)
        ``(count, mode)`` of each search, as in :func:`shift_candidates`.
    iterations : int
        Newton steps.

    Returns
    -------
    list of (m, c), ndarrays of shapes (..., count), one pair per search
    """
    p = np.asarray(p, dtype=complex)
    n = p.shape[-1]
    # c(m) for integer m = 0..N-1: the unnormalised inverse FFT (``norm="forward"``), which is
    # ``ifft(p) * N`` bit for bit when N is a power of two (the scaling is exact) in one pass less
    scores = np.fft.ifft(p, axis=-1, norm="forward")
    if iterations >= 1:
        # the first Newton step from an integer shift needs c, c', c'' there: inverse FFTs
        # score them at every integer shift at once, with no phasors
        theta = 2 * np.pi * frequencies(n) / n
        derivs = [np.fft.ifft(p * (1j * theta) ** d, axis=-1, norm="forward") for d in (1, 2)]
    out = []
    for count, mode in searches:
        at = _peak_shifts(np.abs(scores) if mode == "abs" else scores.real, count)
        m0 = at.astype(float)
        m0 = np.where(m0 >= n / 2, m0 - n, m0)
        if iterations < 1:
            out.append((m0, trig_series(p[..., None, :], m0)))
            continue
        c0 = np.take_along_axis(scores, at, -1)
        c1, c2 = (np.take_along_axis(d, at, -1) for d in derivs)
        step = _newton_step(c0, c1, c2, mode)
        m = m0 + step
        if iterations == 1:
            # c at the refined shift from its Taylor series to the second order: |step| <= 1/2, and
            # the series' derivatives fall off with the outline's spectrum (on a smooth outline,
            # 3e-6 relative at worst: far below what the fit leaves)
            out.append((m, c0 + step * (c1 + step * c2 / 2)))
            continue
        m = refine_shift(p[..., None, :], m, mode, iterations - 1, around=m0)
        out.append((m, trig_series(p[..., None, :], m)))
    return out


def _peak_shifts(key: np.ndarray, count: int) -> np.ndarray:
    """Integer shifts (..., count) of the ``count`` best cyclic local maxima of ``key`` (..., N),
    best first; where there are fewer, the best is repeated."""
    if count == 1:
        return np.argmax(key, axis=-1)[..., None]
    # a peak is >= both cyclic neighbours (compared by slices: no rolled copies)
    peak = np.empty(key.shape, dtype=bool)
    np.greater_equal(key[..., 1:], key[..., :-1], out=peak[..., 1:])
    peak[..., 0] = key[..., 0] >= key[..., -1]
    peak[..., :-1] &= key[..., :-1] >= key[..., 1:]
    peak[..., -1] &= key[..., -1] >= key[..., 0]
    neg = -key  # minus the score of each peak, inf elsewhere (putmask: a third of a where's time)
    np.putmask(neg, ~peak, np.inf)
    # the best left, count times (a few vectorised scans: faster than a partition for few peaks)
    ranked = np.empty(key.shape[:-1] + (count,), dtype=np.intp)
    valid = np.empty(ranked.shape, dtype=bool)
    for c in range(count):
        best = np.argmin(neg, axis=-1)[..., None]
        ranked[..., c:c + 1] = best
        valid[..., c:c + 1] = np.take_along_axis(neg, best, -1) < np.inf  # a peak, not one taken
        if c < count - 1:
            np.put_along_axis(neg, best, np.inf, -1)
    return np.where(valid, ranked, ranked[..., :1])


def _newton_step(c, c1, c2, mode):
    """Newton step on ``|c(m)|^2`` (``"abs"``) or ``Re c(m)`` from its derivatives, at most half a
    sample, zero where the function is not concave there, or flat: a round outline scores every
    shift alike, and a step there would only turn it by an arbitrary amount."""
    if mode == "abs":
        g1 = 2 * np.real(np.conj(c) * c1)
        g2 = 2 * (np.abs(c1) ** 2 + np.real(np.conj(c) * c2))
        flat = 1e-9 * np.abs(c) ** 2
    else:
        g1 = c1.real
        g2 = c2.real
        flat = 1e-9 * np.abs(c)
    with np.errstate(divide="ignore", invalid="ignore"):
        step = np.where(g2 < -flat, -g1 / g2, 0.0)
    return np.clip(np.nan_to_num(step), -0.5, 0.5)


def _phasors(m: np.ndarray, n: int) -> np.ndarray:
    """``exp(2j*pi*w*m/N)`` for the signed frequencies, shape ``m.shape + (n,)``, by powers
    of one phasor (a complex product per entry instead of an exponential)."""
    z = np.exp(2j * np.pi * np.asarray(m, dtype=float) / n)[..., None]
    half = n // 2
    pos = np.cumprod(np.broadcast_to(z, z.shape[:-1] + (half,)), axis=-1)  # z^1 .. z^(N//2)
    top = (n + 1) // 2
    out = np.empty(z.shape[:-1] + (n,), dtype=complex)
    out[..., 0] = 1.0
    out[..., 1:top] = pos[..., : top - 1]
    out[..., top:] = np.conj(pos[..., :half])[..., ::-1]  # |z| = 1: z^-k = conj(z^k)
    return out


def shift_phasors(m: np.ndarray, n: int) -> np.ndarray:
    """The factors by which :func:`shift` moves descriptors by ``m``, shape ``m.shape + (n,)``:
    to compute once where one loop shifts by the same ``m`` several times (:func:`shift_by`)."""
    return _phasors(np.asarray(m, dtype=float), n)


def shift_by(a: np.ndarray, e: np.ndarray, back: bool = False) -> np.ndarray:
    """``shift(a, m)`` (``shift(a, -m)`` with ``back``) from ``e = shift_phasors(m, n)``, bit for bit
    (with ``back`` and ``m = 0`` exactly, a zero imaginary part may differ in sign; no product with
    a non-zero number sees it).

    The product is taken as :func:`shift` takes it, with a new array on the right: numpy may
    multiply into such a temporary in place, which puts it on the left, and the last bits of a
    complex product depend on the order of its operands.
    """
    return a * (_reversed(e) if back else e.copy())


def _reversed(e: np.ndarray) -> np.ndarray:
    """The phasors of ``-m`` from those of ``m``, as :func:`_phasors` gives them: ``|z| = 1``, so
    ``z^-k = conj(z^k)``."""
    out = np.conj(e)
    out[..., 0] = 1.0
    return out


def series_derivatives(p: np.ndarray, m: np.ndarray, phasors: np.ndarray | None = None):
    """``c(m)``, ``c'(m)`` and ``c''(m)`` of :func:`trig_series` at real shifts (shapes ``m.shape``);
    ``phasors``, if given, are those of ``m`` (:func:`shift_phasors`)."""
    n = p.shape[-1]
    theta = 2 * np.pi * frequencies(n) / n
    e = _phasors(np.asarray(m, dtype=float), n) if phasors is None else phasors
    return (np.einsum("...w,...w->...", p, e), np.einsum("...w,...w->...", p * (1j * theta), e),
            np.einsum("...w,...w->...", p * (-(theta**2)), e))


def refine_shift(p: np.ndarray, m0: np.ndarray, mode: str = "abs", iterations: int = 3,
                 around: np.ndarray | None = None) -> np.ndarray:
    """Newton's method on ``Re c(m)`` or ``|c(m)|^2`` from ``m0``, staying within one sample of
    ``around`` (default ``m0``).

    Parameters
    ----------
    p : complex ndarray, shape (..., N)
    m0 : ndarray, shape (...)
    """
    m = np.asarray(m0, dtype=float).copy()
    lo_hi = np.asarray(m0 if around is None else around, dtype=float)
    for _ in range(iterations):
        m = np.clip(m + _newton_step(*series_derivatives(p, m), mode), lo_hi - 1.0, lo_hi + 1.0)
    return m
