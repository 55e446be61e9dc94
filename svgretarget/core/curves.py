"""Cubic Béziers from band-limited contours.

A contour's Fourier series gives exact positions and tangents at any parameter. The segments
run between knots, parameters shared by every frame of a part (an animation of ``d`` needs the
same commands at every frame): the parameters of the nodes the artist drew in the target keys
(:func:`drawn_knots`), and more where the fit is not within a tolerance (:func:`plan`). Each
segment's ends are on the series at its knots; its handles are fitted by least squares to the
samples between them (:func:`fit`): along the series' tangent at a smooth knot, so that both
segments meeting there share its direction (G1), and free at a cusp (a corner of the keys).

The older construction, equal cubic Hermite segments (:func:`hermite`) of a count from a fixed
ladder (:func:`segments_for`), serves as a reference.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import rowwise
from .fourier import contour, frequencies

#: Segment counts tried, in order (all even, so an out-and-back open path cuts at a knot).
LADDER = (4, 6, 8, 12, 16, 24, 32, 48, 64, 96, 128, 192, 256)


def evaluate(a: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Points and derivatives of the Fourier series at parameters ``u`` (turns).

    Parameters
    ----------
    a : complex ndarray, shape (..., N)
        Descriptors (``fft(z) / N``).
    u : ndarray, shape (M,)
        Parameters in turns; ``u = k / N`` is sample ``k``.

    Returns
    -------
    z, dz : complex ndarrays, shape (..., M)
        ``z(u)`` and ``dz/du``. The Nyquist term is split evenly between ``+-N/2``.
    """
    a = np.asarray(a, dtype=complex)
    n = a.shape[-1]
    w = frequencies(n).astype(float)
    coef = a.copy()
    if n % 2 == 0:
        # split the Nyquist term between +N/2 and -N/2 so that the series is smooth between samples
        nyq = coef[..., n // 2].copy()
        coef[..., n // 2] = nyq / 2
        coef = np.concatenate([coef, (nyq / 2)[..., None]], axis=-1)
        w = np.append(w, n / 2)
    e = np.exp(2j * np.pi * np.outer(w, u))  # (N', M)
    return rowwise.matmul(coef, e), rowwise.matmul(coef, 2j * np.pi * w[:, None] * e)


def hermite(a: np.ndarray, segments: int) -> np.ndarray:
    """Control points of ``segments`` equal cubic Hermite segments of each closed contour.

    Parameters
    ----------
    a : complex ndarray, shape (..., N)
    segments : int

    Returns
    -------
    complex ndarray, shape (..., segments, 4)
        ``P0, P1, P2, P3`` of each segment; segment ``i`` runs from ``u = i/S`` to ``(i+1)/S``.
    """
    u = np.arange(segments + 1) / segments
    z, dz = evaluate(a, u)
    h = 1.0 / segments
    p0, p3 = z[..., :-1], z[..., 1:]
    p1 = p0 + dz[..., :-1] * h / 3
    p2 = p3 - dz[..., 1:] * h / 3
    return np.stack([p0, p1, p2, p3], axis=-1)


def bezier_points(ctrl: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Points of cubic Béziers (``ctrl`` (..., 4)) at local parameters ``tau`` (M,): (..., M)."""
    t = np.asarray(tau)[:, None]
    basis = np.hstack([(1 - t) ** 3, 3 * t * (1 - t) ** 2, 3 * t**2 * (1 - t), t**3])  # (M, 4)
    return ctrl @ basis.T


def deviation(a: np.ndarray, segments: int, probes: int = 4) -> np.ndarray:
    """Worst distance between each contour and its Hermite Béziers, at interior probes.

    Returns
    -------
    ndarray, shape (...)
    """
    ctrl = hermite(a, segments)
    tau = np.arange(1, probes + 1) / (probes + 1)
    approx = bezier_points(ctrl, tau)  # (..., S, probes)
    u = (np.arange(segments)[:, None] + tau[None, :]).ravel() / segments
    exact, _ = evaluate(a, u)
    exact = exact.reshape(approx.shape)
    return np.max(np.abs(approx - exact), axis=(-1, -2))


def segments_for(a: np.ndarray, tolerance: float, at_least: int = 0) -> int:
    """The least segment count in :data:`LADDER`, not below ``at_least``, within ``tolerance``
    for every contour of ``a`` (the largest count if none is)."""
    flat = np.asarray(a).reshape(-1, np.asarray(a).shape[-1])
    for s in LADDER:
        if s >= at_least and np.all(deviation(flat, s) <= tolerance):
            return s
    return LADDER[-1]


@dataclass(frozen=True)
class Knots:
    """Where one contour's segments end, the same for every frame: ``u`` (S,) sorted parameters
    in turns in ``[0, 1)``, ``cusp`` (S,) bool, whether the segments meeting there may turn.
    An open path (traced out and back) has knots at 0 and 1/2 and mirrored ones between."""

    u: np.ndarray
    cusp: np.ndarray
    open: bool = False

    @property
    def letters(self) -> str:
        """``sodipodi:nodetypes`` of the knots in order: ``c`` a cusp, ``s`` a smooth node."""
        return "".join("c" if c else "s" for c in self.cusp)


def _knots(u: np.ndarray, cusp: np.ndarray, is_open: bool) -> Knots:
    """Knots sorted and without repeats (a cusp wins); an open path's made symmetric about 1/2."""
    u = np.mod(np.asarray(u, dtype=float), 1.0)
    cusp = np.asarray(cusp, dtype=bool)
    if is_open:  # the first half, mirrored; the ends are corners
        half = (u > 1e-9) & (u < 0.5 - 1e-9)
        h, hc = u[half], cusp[half]
        u = np.concatenate([[0.0, 0.5], h, 1.0 - h])
        cusp = np.concatenate([[True, True], hc, hc])
    order = np.lexsort((~cusp, u))
    u, cusp = u[order], cusp[order]
    keep = np.concatenate([[True], np.diff(u) > 1e-9])
    if u.size > 1 and 1.0 - u[-1] + u[0] <= 1e-9:
        keep[-1] = False
        cusp[0] |= cusp[-1]
    # a repeat takes the cusp of its first (the lexsort put cusps first)
    return Knots(u[keep], cusp[keep], is_open)


def even_knots(segments: int = 4, is_open: bool = False) -> Knots:
    """``segments`` equal segments, smooth knots (an open path's ends are cusps)."""
    u = np.arange(segments) / segments
    return _knots(u, np.zeros(segments, dtype=bool), is_open)


def _circular(d: np.ndarray) -> np.ndarray:
    return (d + 0.5) % 1.0 - 0.5


def drawn_knots(nodes, shifts, samples: int, corner: float, is_open: bool = False) -> Knots:
    """Knots at the nodes the artist drew, in the registered keys' shared parametrisation.

    Parameters
    ----------
    nodes : sequence over the K keys of ``(u, turn)``
        The drawn nodes' parameters on each key's sampled contour (turns) and the turn of the
        tangent at each (degrees), as the ``sample`` stage gives them.
    shifts : ndarray (K,)
        Samples each key was shifted by to register it (``register``): a node at ``u`` is at
        ``u - shift / samples`` on the registered key.
    corner : float
        A node whose tangent turns by more than this (degrees) is a cusp.

    The keys' nodes are averaged when every key has as many as the first, in the same order
    (each key's nearest the first's, every one within half the first's least spacing); else the
    first key's are the knots. A node is a cusp when it is one in any key averaged.
    """
    keys = [(np.mod(np.asarray(u, dtype=float) - m / samples, 1.0), np.asarray(t, dtype=float) > corner)
            for (u, t), m in zip(nodes, shifts)]
    ref, ref_cusp = keys[0]
    if ref.size == 0:
        return even_knots(4, is_open)
    order = np.argsort(ref, kind="stable")
    ref, ref_cusp = ref[order], ref_cusp[order]
    gap = np.min(np.diff(np.append(ref, ref[0] + 1.0))) if ref.size > 1 else 1.0
    offsets, cusp = [np.zeros_like(ref)], ref_cusp.copy()
    for u, c in keys[1:]:
        if u.size != ref.size:
            continue
        o = np.argsort(u, kind="stable")
        u, c = u[o], c[o]
        # the rotation of this key's nodes that lies nearest the reference's
        rolls = np.stack([_circular(np.roll(u, -r) - ref) for r in range(u.size)])
        r = int(np.argmin(np.sum(rolls**2, axis=1)))
        if np.max(np.abs(rolls[r])) < gap / 2:
            offsets.append(rolls[r])
            cusp |= np.roll(c, -r)
    u = ref + np.mean(offsets, axis=0)
    return _knots(u, cusp, is_open)


def _segments(knots: Knots, samples: int):
    """Per segment its start knot, its span in turns, and the samples (indices and local
    parameters, padded; ``mask`` says which are real) that lie in it."""
    u = knots.u
    s = u.size
    h = np.mod(np.roll(u, -1) - u, 1.0)
    if s == 1:
        h = np.ones(1)
    us = np.arange(samples) / samples
    seg = (np.searchsorted(u, us, side="right") - 1) % s
    tau = np.mod(us - u[seg], 1.0) / h[seg]
    counts = np.bincount(seg, minlength=s)
    q = max(1, int(counts.max()))
    order = np.argsort(seg, kind="stable")
    slot = np.arange(samples) - np.repeat(np.cumsum(counts) - counts, counts)
    idx = np.zeros((s, q), dtype=int)
    tq = np.zeros((s, q))
    mask = np.zeros((s, q), dtype=bool)
    idx[seg[order], slot] = order
    tq[seg[order], slot] = tau[order]
    mask[seg[order], slot] = True
    return h, idx, tq, mask


def fit(a: np.ndarray, knots: Knots, reparametrise: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """Cubic Béziers between ``knots`` fitted to each contour's samples.

    Segment ``i`` runs from the series at ``u[i]`` to the series at ``u[i + 1]``. Its handles
    are fitted by least squares to the contour's samples between the two (``N`` per contour, at
    ``u = j / N``): at a smooth knot along the series' tangent there, with a length of their
    own, at a cusp in any direction. Each sample's parameter on the Bézier is then moved to the
    nearest point (a Newton step) and the handles fitted again, ``reparametrise`` times. A
    segment with too few samples to fit keeps the cubic Hermite handles (a small ridge term).

    Parameters
    ----------
    a : complex ndarray, shape (..., N)
        Descriptors.
    knots : Knots

    Returns
    -------
    ctrl : complex ndarray, shape (..., S, 4)
    deviation : ndarray, shape (..., S)
        Largest distance from a sample in each segment to its Bézier (nearest point, after one
        more Newton step); 0 for a segment without samples.

    Notes
    -----
    The arithmetic runs on real arrays (half the work of complex products): the coordinates
    x, y on a leading axis of 2, then a segment's samples (Q), then the frames and the segments
    (F, S), so that a segment's values broadcast over whole contiguous planes. The handles are
    four coordinates per segment, ``P1 = P0 + t0 (a + ib)`` and ``P2 = P3 - t3 (c + id)``, of
    which a smooth end keeps one (``b = 0`` or ``d = 0``): a segment between smooth knots is a
    2 x 2 system, solved in closed form for all of them at once, and only the segments with a
    cusp end take the general solve. The frames go in blocks of :data:`BLOCK` samples, whose
    arrays stay in the cache.
    """
    a = np.asarray(a, dtype=complex)
    lead, n = a.shape[:-1], a.shape[-1]
    a = a.reshape(-1, n)
    h, idx, tq, mask = _segments(knots, n)
    samples = contour(a, n)[:, idx.T]  # (F, Q, S)
    zk, dzk = evaluate(a, knots.u)  # (F, S)
    frames = max(1, BLOCK // n)
    done = [_fit(samples[i:i + frames], zk[i:i + frames], dzk[i:i + frames], knots.cusp, h, tq, mask, reparametrise)
            for i in range(0, max(a.shape[0], 1), frames)]
    ctrl, dev = np.concatenate([c for c, _ in done]), np.concatenate([d for _, d in done])
    return ctrl.reshape(lead + ctrl.shape[1:]), dev.reshape(lead + dev.shape[1:])


#: Samples :func:`fit` takes at once (whole frames, at least one): 64 frames of 256, 10 % faster
#: than 256 frames at once.
BLOCK = 2**14


def _fit(samples: np.ndarray, zk: np.ndarray, dzk: np.ndarray, cusp: np.ndarray, h: np.ndarray,
         tq: np.ndarray, mask: np.ndarray, reparametrise: int) -> tuple[np.ndarray, np.ndarray]:
    """:func:`fit` of a block of frames.

    Parameters
    ----------
    samples : complex ndarray, shape (F, Q, S)
        Each segment's samples (padded).
    zk, dzk : complex ndarrays, shape (F, S)
        The series and its derivative at the knots.
    cusp : bool ndarray, shape (S,)
    h, tq, mask
        From :func:`_segments` (``tq`` and ``mask`` (S, Q)).
    reparametrise : int

    Returns
    -------
    ctrl : complex ndarray, shape (F, S, 4)
    deviation : ndarray, shape (F, S)
    """
    samples = np.moveaxis(samples, 1, 0)
    z = np.stack([samples.real, samples.imag])  # (2, Q, F, S)
    p0, d0 = np.stack([zk.real, zk.imag]), np.stack([dzk.real, dzk.imag])  # (2, F, S)
    p3, d3 = np.roll(p0, -1, axis=-1), np.roll(d0, -1, axis=-1)
    chord = p3 - p0
    t0, t3 = _unit(d0, chord), _unit(d3, chord)
    # each coordinate's handle direction: P1 = P0 + a t0 + b (i t0), P2 = P3 - c t3 - d (i t3)
    dirs = np.stack([t0, _perp(t0), -t3, -_perp(t3)])  # (4, 2, F, S)
    hermite_x = np.sqrt(_dot(d0, d0)) * h / 3, np.sqrt(_dot(d3, d3)) * h / 3  # a and c, (F, S)
    free0, free3 = cusp, np.roll(cusp, -1)
    loose = np.flatnonzero(free0 | free3)  # the segments with a cusp end
    w = mask.T[:, None].astype(float)  # (Q, 1, S)
    zw = (z - p0[:, None]) * w  # the samples from P0, masked
    tau = tq.T[:, None]  # (Q, 1, S) on the first pass, the same for every frame; then (Q, F, S)
    tangent = None
    for step in range(reparametrise + 1):
        m = 1 - tau
        tm = 3 * tau * m * w
        b1, b2 = tm * m, tm * tau  # the Bernstein basis of the handles (masked)
        y = zw - (tau * tau * (3 - 2 * tau) * w) * chord[:, None]  # the samples less the ends' part
        x = np.zeros((4,) + chord.shape[1:])  # (4, F, S): a, b, c, d
        g, r = _normal([b1, b2], dirs[[0, 2]], y, tangent)
        lam = 1e-4 * (g[0][0] + g[1][1]) / 2 + 1e-12  # a ridge toward the Hermite handles
        g00, g01, g11 = g[0][0] + lam, g[0][1], g[1][1] + lam
        r0, r1 = r[0] + lam * hermite_x[0], r[1] + lam * hermite_x[1]
        det = g00 * g11 - g01 * g01
        x[0], x[2] = (g11 * r0 - g01 * r1) / det, (g00 * r1 - g01 * r0) / det
        if loose.size:
            x[:, :, loose] = _solve_loose(b1, b2, dirs, y, tangent, loose, lam, hermite_x, free0, free3)
        x[0] = np.where(free0, x[0], np.maximum(x[0], 0.0))  # no handle turned back
        x[2] = np.where(free3, x[2], np.maximum(x[2], 0.0))
        p1 = p0 + x[0] * dirs[0] + x[1] * dirs[1]
        p2 = p3 + x[2] * dirs[2] + x[3] * dirs[3]
        ctrl = np.stack([p0, p1, p2, p3], axis=-1)  # (2, F, S, 4)
        tau, tangent, off = _nearest(ctrl, z, tau, tangent=step < reparametrise)  # no refit after the last
        dev = np.sqrt(np.max(_dot(off, off) * w, axis=0))  # the root of the largest: of (F, S), not (Q, F, S)
        if step == 0:
            best, best_dev = ctrl, dev
        else:  # each segment of each frame keeps its best fit (a refit can also do worse)
            better = dev < best_dev
            best = np.where(better[..., None], ctrl, best)
            best_dev = np.where(better, dev, best_dev)
    return best[0] + 1j * best[1], best_dev


def _dot(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Dot products of vectors (2, ...) (x, y on the first axis): (...). einsum makes no
    temporaries: on arrays this large the allocations cost more than the arithmetic."""
    return np.einsum("i...,i...->...", p, q)


def _perp(p: np.ndarray) -> np.ndarray:
    """Vectors (2, ...) turned a quarter anticlockwise (``i p``)."""
    return np.stack([-p[1], p[0]])


def _sum(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """``sum(p * q)`` over the samples, arrays (..., Q, F, S): (..., F, S)."""
    return np.einsum("...qfs,...qfs->...fs", p, q)


def _normal(basis: list, dirs: np.ndarray, y: np.ndarray, tangent: np.ndarray | None) -> tuple[list, list]:
    """The normal equations of ``k`` handle coordinates of each segment of each frame.

    Coordinate ``j`` moves its handle by ``basis[j] * dirs[j]`` at the samples; the fit
    minimises the squared distance from ``y`` (the samples less the ends' part), and when a
    ``tangent`` is given the part of it along the Bézier only weighs ``SLIDE ** 2`` (the samples
    may slide along the curve, as the nearest point does).

    Parameters
    ----------
    basis : list of k ndarrays, shape (Q, 1, S) or (Q, F, S)
    dirs : ndarray, shape (k, 2, F, S)
    y : ndarray, shape (2, Q, F, S)
    tangent : ndarray, shape (2, Q, F, S), or None
        The Bézier's unit tangent at the samples.

    Returns
    -------
    g : k lists of k ndarrays (F, S)
        The matrix, symmetric.
    r : list of k ndarrays (F, S)
        The right-hand side.
    """
    k = len(basis)
    # a residual v weighs |v|^2 - (1 - SLIDE^2) (T . v)^2: the first term needs only the sums
    # of the basis (per segment: the directions are the same at every sample), the second the tangents
    if tangent is not None:
        along = [b * _dot(tangent, d[:, None]) for b, d in zip(basis, dirs)]
        y_along = _dot(tangent, y)
    g = [[None] * k for _ in range(k)]
    r = []
    for i in range(k):
        r.append(_dot(dirs[i], _sum(y, basis[i])))
        if tangent is not None:
            r[i] = r[i] - (1 - SLIDE**2) * _sum(along[i], y_along)
        for j in range(i, k):
            gij = _dot(dirs[i], dirs[j]) * _sum(basis[i], basis[j])
            if tangent is not None:
                gij = gij - (1 - SLIDE**2) * _sum(along[i], along[j])
            g[i][j] = g[j][i] = gij
    return g, r


def _solve_loose(b1, b2, dirs, y, tangent, loose, lam, hermite_x, free0, free3) -> np.ndarray:
    """The handle coordinates of the segments with a cusp end, from the general 4 x 4 system; a
    smooth end's coordinate across its tangent is 0.

    Parameters
    ----------
    b1, b2, dirs, y, tangent
        As :func:`_fit` gives them to :func:`_normal`, for every segment.
    loose : int ndarray, shape (L,)
        The segments.
    lam : ndarray, shape (F, S)
        The weight of the ridge toward ``hermite_x`` (a and c, each (F, S)).
    free0, free3 : bool ndarrays, shape (S,)
        Whether each segment's start, end is a cusp.

    Returns
    -------
    ndarray, shape (4, F, L)
        a, b, c, d.
    """
    sub = [b[..., loose] for b in (b1, b1, b2, b2)]
    g, r = _normal(sub, dirs[..., loose], y[..., loose], None if tangent is None else tangent[..., loose])
    g = np.stack([np.stack(row, axis=-1) for row in g], axis=-2)  # (F, L, 4, 4)
    r = np.stack(r, axis=-1)
    ridge = lam[:, loose]
    g = g + ridge[..., None, None] * np.eye(4)
    r[..., 0] += ridge * hermite_x[0][:, loose]
    r[..., 2] += ridge * hermite_x[1][:, loose]
    for j, fixed in ((1, ~free0[loose]), (3, ~free3[loose])):  # a smooth end's handle stays on the tangent
        g[:, fixed, j, :] = 0.0
        g[:, fixed, :, j] = 0.0
        g[:, fixed, j, j] = 1.0
        r[:, fixed, j] = 0.0
    return np.moveaxis(np.linalg.solve(g, r[..., None])[..., 0], -1, 0)


def _unit(d: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """``d / |d|`` of vectors (2, ...), or the fallback's direction (broadcast to ``d``) where ``d``
    vanishes, or (1, 0) where both do."""
    m = np.sqrt(_dot(d, d))
    small = m <= 1e-12 * (1 + np.sqrt(_dot(fallback, fallback)))
    if small.any():  # rare: only then the fallback's arrays
        d = np.where(small, fallback, d)
        m = np.sqrt(_dot(d, d))
        d = np.where(m > 0, d, np.array([1.0, 0.0]).reshape((2,) + (1,) * (d.ndim - 1)))
        m = np.where(m > 0, m, 1.0)
    return d / m


def _power(ctrl: np.ndarray) -> tuple:
    """Power-basis coefficients ``k0 + k1 t + k2 t^2 + k3 t^3`` of Béziers (2, F, S, 4), each
    (2, 1, F, S) to broadcast over the samples."""
    c0, c1, c2, c3 = np.moveaxis(ctrl, -1, 0)[:, :, None]
    return c0, 3 * (c1 - c0), 3 * (c2 - 2 * c1 + c0), c3 - 3 * c2 + 3 * c1 - c0


def _nearest(ctrl: np.ndarray, z: np.ndarray, tau: np.ndarray,
             tangent: bool = True) -> tuple[np.ndarray, np.ndarray | None, np.ndarray]:
    """:data:`NEWTON` Newton steps of each parameter ``tau`` toward the point of a Bézier nearest
    a sample, kept in ``[0, 1]``.

    Parameters
    ----------
    ctrl : ndarray, shape (2, F, S, 4)
        Control points, x and y on the first axis.
    z : ndarray, shape (2, Q, F, S)
        The samples.
    tau : ndarray, shape (Q, F, S) or (Q, 1, S)
    tangent : bool
        Whether to return the tangent.

    Returns
    -------
    tau : ndarray, shape (Q, F, S)
    tangent : ndarray, shape (2, Q, F, S), or None
        The unit tangent at ``tau`` (None unless ``tangent``).
    off : ndarray, shape (2, Q, F, S)
        The point at ``tau`` less the sample.
    """
    k = _power(ctrl)
    dk = (k[1], 2 * k[2], 3 * k[3])  # the derivative's
    for _ in range(NEWTON):
        e = _poly(tau, k)
        e -= z
        d1 = _poly(tau, dk)
        num = _dot(e, d1)
        # e . z'' = e . (2 k2 + 6 k3 tau): the segments' coefficients dotted first, on the samples' scalars
        den = _poly(tau, (_dot(e, dk[1]), _dot(e, 2 * dk[2])))
        den += _dot(d1, d1)
        step = np.divide(num, den, out=np.zeros_like(num), where=den > 0)
        tau = np.clip(np.subtract(tau, step, out=step), 0.0, 1.0, out=step)
    off = _poly(tau, k)
    off -= z
    if not tangent:
        return tau, None, off
    return tau, _unit(_poly(tau, dk), (ctrl[..., 3] - ctrl[..., 0])[:, None]), off


def _poly(tau: np.ndarray, coef: tuple) -> np.ndarray:
    """``sum(coef[j] * tau ** j)`` by Horner's rule, broadcast (2, Q, F, S), in one buffer."""
    out = tau * coef[-1]
    for c in coef[-2:0:-1]:
        out += c
        out *= tau
    out += coef[0]
    return out


#: Newton steps toward each sample's nearest point on the Bézier, per refit.
NEWTON = 1

#: Weight of the distance along the curve against the distance across it, when :func:`fit` refits.
SLIDE = 0.03

#: Most segments :func:`plan` gives a contour.
MAX_SEGMENTS = 1024


def plan(a: np.ndarray, knots: Knots, tolerance: float, max_segments: int = MAX_SEGMENTS) -> Knots:
    """``knots`` with more where the Béziers of :func:`fit` deviate from any contour of ``a``
    (..., N) by more than ``tolerance``: each such segment is split in two at its middle
    parameter (a smooth knot), the same for every contour, until all are within it, a segment
    is shorter than a sample, or there are ``max_segments``."""
    return plan_fit(a, knots, tolerance, max_segments)[0]


def plan_fit(a: np.ndarray, knots: Knots, tolerance: float,
             max_segments: int = MAX_SEGMENTS) -> tuple[Knots, np.ndarray]:
    """:func:`plan`'s knots, and the control points (..., S, 4) that :func:`fit` gives ``a``
    with them (the knots are the same object as ``knots`` when none was added)."""
    a = np.asarray(a, dtype=complex)
    flat = a.reshape(-1, a.shape[-1])
    n = flat.shape[-1]
    while True:
        ctrl, dev = fit(flat, knots)
        if knots.u.size >= max_segments:
            break
        h = np.mod(np.roll(knots.u, -1) - knots.u, 1.0) if knots.u.size > 1 else np.ones(1)
        bad = (dev.max(axis=0) > tolerance) & (h > 1.0 / n)
        if knots.open:  # the way back mirrors the way out
            bad &= knots.u < 0.5
        if not bad.any():
            break
        mid = knots.u[bad] + h[bad] / 2
        room = max_segments - knots.u.size
        mid = mid[: room // 2 if knots.open else room]
        if mid.size == 0:
            break
        knots = _knots(np.concatenate([knots.u, mid, 1.0 - mid if knots.open else mid[:0]]),
                       np.concatenate([knots.cusp, np.zeros(mid.size * (2 if knots.open else 1), dtype=bool)]),
                       knots.open)
    return knots, ctrl.reshape(a.shape[:-1] + ctrl.shape[1:])
