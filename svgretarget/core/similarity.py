"""The rigid part of the motion (paper section 3.1): a similarity ``z -> s*z + t`` per frame.

A similarity is a complex scale ``s`` (rotation ``arg s``, scale ``|s|``) and a translation ``t``.
Matching contours also needs the start-point shift ``m`` (samples), since a frame may be drawn from
any point of its outline.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .fourier import best_shift, contour, shift, shift_candidates, shift_searches


@dataclass(frozen=True)
class SimilarityFit:
    """Best similarities mapping keys onto frames.

    Attributes
    ----------
    scale : complex ndarray, shape (F, K)
    translation : complex ndarray, shape (F, K)
    shift : ndarray, shape (F, K)
        Start-point shift applied to the key before the similarity.
    residual : ndarray, shape (F, K)
        Squared descriptor error left, relative to the frame's own energy (0 is a perfect fit).
    """

    scale: np.ndarray
    translation: np.ndarray
    shift: np.ndarray
    residual: np.ndarray
    candidates: int = 1  # rival fits per key, key-major: column k * candidates + c

    def take(self, rows: slice) -> "SimilarityFit":
        """The similarities of some frames (rows)."""
        return SimilarityFit(self.scale[rows], self.translation[rows], self.shift[rows], self.residual[rows],
                             self.candidates)

    def best_per_key(self, cost: np.ndarray | None = None) -> "SimilarityFit":
        """The best candidate of each key, shapes (F, K): the first (the best fit), or that of
        least ``cost`` (F, K * candidates), ties to the first."""
        if self.candidates == 1:
            return self
        c = self.candidates
        f, kc = self.scale.shape
        if cost is None:
            pick = np.zeros((f, kc // c), dtype=int)
        else:
            pick = np.argmin(cost.reshape(f, kc // c, c), axis=2)
        col = np.arange(kc // c)[None, :] * c + pick
        take = lambda a: np.take_along_axis(a, col, 1)  # noqa: E731
        return SimilarityFit(take(self.scale), take(self.translation), take(self.shift), take(self.residual))


def _energy(a: np.ndarray) -> np.ndarray:
    return np.sum(a.real[..., 1:] ** 2 + a.imag[..., 1:] ** 2, axis=-1)


def fourier_similarity(frames: np.ndarray, keys: np.ndarray, candidates: int = 1,
                       refine: int = 3, upright: bool = False) -> SimilarityFit:
    """Least-squares similarity of each key onto each frame, over all start-point shifts.

    Minimises ``||V - s * shift(S, m) - t||^2`` in the Fourier domain, with no point
    correspondence: for a fixed ``m`` the best ``s`` is closed form, and ``|<shift(S, m), V>|`` is
    scored for every ``m`` by one FFT, then refined below a sample.

    Parameters
    ----------
    frames : complex ndarray, shape (F, N)
        Frame descriptors.
    keys : complex ndarray, shape (K, N) or (F, K, N)
        Key descriptors (the same for every frame, or one set per frame).

    candidates : int
        Keep this many rival start points per key (the best local maxima over the shift); the
        result then has shapes (F, K * candidates), key-major.
    refine : int
        Newton steps below a sample (1 is enough to rank candidates).
    upright : bool
        Add one more candidate per key (after the others): the start point that fits best with
        the rotation held at 0, with its own least-squares scale. Where the outline is round its
        rotation is not seen by the fit, and this is the candidate that keeps the keys'
        orientation rather than an arbitrary one.

    Returns
    -------
    SimilarityFit
    """
    v = np.asarray(frames, dtype=complex)
    s_keys = np.asarray(keys, dtype=complex)
    vc = v.copy()
    vc[:, 0] = 0
    sc = s_keys.copy()  # (K, N) or (F, K, N): never broadcast to every frame before it must be
    sc[..., 0] = 0
    # c(m) = sum conj(V) S e^{i theta m} = conj(<shift(S, m), V>)
    p = np.conj(vc)[:, None, :] * sc
    if upright:
        (m, c), (mu, cu) = shift_searches(p, [(candidates, "abs"), (1, "real")], iterations=refine)
        m, c = np.concatenate([m, mu], -1), np.concatenate([c, cu], -1)
        candidates += 1
    else:
        m, c = shift_candidates(p, candidates, mode="abs", iterations=refine)
    return _from_scores(v, s_keys, m, c, candidates)


def turned_similarity(frames: np.ndarray, keys: np.ndarray, rotation: np.ndarray, refine: int = 1) -> SimilarityFit:
    """Each key onto each frame with its rotation held at ``rotation``: the start point that
    fits best so turned, and the least-squares complex scale there (its angle near the given one).

    A start in a rotation basin the frame's own best peaks may leave out, e.g. its neighbour's
    in a sequence.

    Parameters
    ----------
    frames : complex ndarray, shape (F, N)
    keys : complex ndarray, shape (K, N)
    rotation : ndarray, shape (F,)
        Radians.

    Returns
    -------
    SimilarityFit
        Shapes (F, K).
    """
    v = np.asarray(frames, dtype=complex)
    s_keys = np.asarray(keys, dtype=complex)
    vc = v.copy()
    vc[:, 0] = 0
    sc = s_keys.copy()
    sc[..., 0] = 0
    # the scale is conj(c) / energy: its angle is theta where e^{i theta} c is real and positive
    turn = np.exp(1j * np.asarray(rotation, dtype=float))[:, None, None]
    m, c = shift_candidates(turn * np.conj(vc)[:, None, :] * sc, 1, mode="real", iterations=refine)
    return _from_scores(v, s_keys, m, c / turn, 1)


def _from_scores(v, s_keys, m, c, candidates):
    """The similarities at shifts ``m`` with scores ``c`` (F, K, C), as a SimilarityFit (F, K C)."""
    f = m.shape[0]
    m, c = m.reshape(f, -1), c.reshape(f, -1)
    key_energy = np.broadcast_to(np.repeat(_energy(s_keys), candidates, axis=-1), m.shape)
    key_mean = np.repeat(s_keys[..., 0], candidates, axis=-1)
    frame_energy = _energy(v)[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = np.conj(c) / key_energy
        residual = 1.0 - np.abs(c) ** 2 / (key_energy * frame_energy)
    translation = v[:, None, 0] - scale * key_mean
    return SimilarityFit(scale, translation, m, np.clip(residual, 0.0, None), candidates)


def local_similarity(frames: np.ndarray, blends: np.ndarray, m: np.ndarray,
                     phasors: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The similarity of each blend onto its frame by one Newton step on the shift from ``m``:
    a refit near a converged one, with no search over every shift.

    Parameters
    ----------
    frames, blends : complex ndarray, shape (F, N)
    m : ndarray, shape (F,)
    phasors : complex ndarray, shape (F, N), optional
        Those of a shift by ``m`` (:func:`~svgretarget.core.fourier.shift_phasors`), if at hand.

    Returns
    -------
    scale : complex ndarray, shape (F,)
    shift : ndarray, shape (F,)
    """
    from .fourier import _newton_step, series_derivatives

    v = np.asarray(frames, dtype=complex)
    b = np.asarray(blends, dtype=complex)
    p = np.conj(v) * b
    p[:, 0] = 0
    c, c1, c2 = series_derivatives(p, m, phasors)
    step = _newton_step(c, c1, c2, "abs")
    c = c + step * (c1 + step * c2 / 2)
    energy = _energy(b)
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = np.conj(c) / energy
    return scale, m + step


def _principal_frame(z: np.ndarray) -> tuple[complex, float, float]:
    """Bounding-box centre, orientation and half-size of a contour in its principal-axis frame."""
    c = z.mean()
    d = z - c
    cxx = np.mean(d.real**2)
    cyy = np.mean(d.imag**2)
    cxy = np.mean(d.real * d.imag)
    phi = 0.5 * np.arctan2(2 * cxy, cxx - cyy)
    u = d * np.exp(-1j * phi)
    if np.sum(u.real**3) < 0:  # the axis has two directions: take the one the shape leans to
        phi += np.pi
        u = -u
    lo = complex(u.real.min(), u.imag.min())
    hi = complex(u.real.max(), u.imag.max())
    mid = (lo + hi) / 2
    half = float(np.max(np.abs(np.concatenate([(u - mid).real, (u - mid).imag]))))
    return c + mid * np.exp(1j * phi), float(phi), half


def bbox_similarity(frames: np.ndarray, keys: np.ndarray, samples: int | None = None) -> SimilarityFit:
    """The paper's bounding-box similarity (eq. 7-9), then the best start-point shift.

    ``Sim = -T_O1 M1 R M2 T_O2``: move the key's box centre to the origin, scale by
    ``max1 / max2`` (largest absolute box coordinate of frame and key), rotate by the difference
    of orientations, and move to the frame's box centre. The paper does not say how the angles
    ``theta_1, theta_2`` are measured; here each is the principal axis of the contour's second
    moments, its direction chosen by the sign of the third moment, and the boxes are taken in
    that axis frame (so the box turns with the shape).

    Parameters
    ----------
    frames : complex ndarray, shape (F, N)
    keys : complex ndarray, shape (K, N)
    samples : int, optional
        Number of contour samples used for the boxes (default ``N``).
    """
    v = np.asarray(frames, dtype=complex)
    k = np.asarray(keys, dtype=complex)
    zv = contour(v, samples)
    zk = contour(k, samples)
    fv = [_principal_frame(z) for z in zv]
    fk = [_principal_frame(z) for z in zk]
    scale = np.empty((v.shape[0], k.shape[0]), dtype=complex)
    trans = np.empty_like(scale)
    for i, (o1, p1, h1) in enumerate(fv):
        for j, (o2, p2, h2) in enumerate(fk):
            s = (h1 / h2) * np.exp(1j * (p1 - p2))
            scale[i, j] = s
            trans[i, j] = o1 - s * o2
    moved = scale[..., None] * k[None]
    moved[..., 0] = 0
    vc = v.copy()
    vc[:, 0] = 0
    # Re <vc, shift(moved, m)>: shift only, the rotation is already fixed by the boxes
    m, c = best_shift(np.conj(vc)[:, None, :] * moved, mode="real")
    aligned = shift(moved, m)
    err = _energy(vc[:, None, :] - aligned)
    with np.errstate(divide="ignore", invalid="ignore"):
        residual = err / _energy(v)[:, None]
    return SimilarityFit(scale, trans, m, residual)


def neighbour_similarity(frames: np.ndarray, candidates: int = 3, prior: float = 0.02) -> tuple[np.ndarray, np.ndarray]:
    """How each frame moved from the one before: the similarity that maps frame ``f`` onto frame
    ``f + 1``, over all start points, with no key involved.

    Consecutive frames of an animation are nearly the same shape, so this registration has little
    of the ambiguity of matching a frame to the keys (two keys that a quarter turn maps onto each
    other). Little, not none: a body with five equal limbs swinging on their own can match its
    neighbour a little better turned by two fifths, and two near-circles, one a little wide and
    one a little tall, match exactly turned a quarter. Frames move little from one to the next,
    so the turn is chosen by ``residual + prior * (1 - cos(turn))``: a half turn must explain
    ``2 * prior`` of the frame's energy more than no turn does.

    Parameters
    ----------
    frames : complex ndarray, shape (F, N)
        Descriptors of one outline per frame.
    candidates : int
        Rival start points scored per pair.
    prior : float
        The price of a turn, see above.

    Returns
    -------
    scale : complex ndarray, shape (F - 1,)
        ``frame[f + 1] ~ scale[f] * shift(frame[f], m) + t``.
    residual : ndarray, shape (F - 1,)
        Relative squared error left by that alignment: small where the frames are one shape
        moved, large at a cut.

    Examples
    --------
    >>> from svgretarget.core.fourier import descriptors
    >>> z = np.exp(2j * np.pi * np.arange(64) / 64) * (1 + 0.3 * np.cos(4 * np.pi * np.arange(64) / 64))
    >>> a = descriptors(np.stack([z, 1.5 * np.exp(0.2j) * np.roll(z, 5)]))
    >>> s, r = neighbour_similarity(a)
    >>> round(float(abs(s[0])), 6), round(float(np.angle(s[0])), 6), bool(r[0] < 1e-9)
    (1.5, 0.2, True)
    """
    v = np.asarray(frames, dtype=complex)
    if v.shape[0] < 2:
        return np.zeros(0, dtype=complex), np.zeros(0)
    # the unturned start point too: between two near-circles it is no peak of the score
    fit = fourier_similarity(v[1:], v[:-1][:, None, :], candidates, refine=3, upright=True)
    pick = np.argmin(fit.residual + prior * (1.0 - np.cos(np.angle(fit.scale))), axis=1)
    rows = np.arange(pick.size)
    return fit.scale[rows, pick], fit.residual[rows, pick]
