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
    return coef @ e, coef @ (2j * np.pi * w[:, None] * e)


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
    """
    a = np.asarray(a, dtype=complex)
    lead, n = a.shape[:-1], a.shape[-1]
    a = a.reshape(-1, n)
    h, idx, tq, mask = _segments(knots, n)
    z = np.ascontiguousarray(contour(a, n)[:, idx])  # (F, S, Q), in order: the arithmetic runs on contiguous rows
    zk, dzk = evaluate(a, knots.u)  # (F, S)
    p0, p3 = zk, np.roll(zk, -1, axis=-1)
    d0, d3 = dzk, np.roll(dzk, -1, axis=-1)
    chord = p3 - p0
    t0 = _unit(d0, chord)
    t3 = _unit(d3, chord)
    free0 = knots.cusp
    free3 = np.roll(knots.cusp, -1)
    zero = np.zeros(p0.shape)
    hermite_x = np.stack([np.abs(d0) * h / 3, zero, np.abs(d3) * h / 3, zero], axis=-1)  # (F, S, 4)
    tau = tq  # (S, Q) on the first pass, the same for every frame; then (F, S, Q)
    tangent = None
    w = mask.astype(float)
    rho = t0 * np.conj(t3)  # (F, S): the turn between the two ends' tangents
    fixed0, fixed3 = ~free0, ~free3
    q = tau.shape[-1]
    design = np.empty(p0.shape + (2 * q, 4))  # the refits' least squares, reused by each
    for step in range(reparametrise + 1):
        m = 1 - tau
        tau3 = 3 * tau
        b1, b2 = tau3 * m * m * w, tau3 * tau * m * w  # the Bernstein basis (masked)
        y = z * w - (m * m * (1 + 2 * tau) * w) * p0[..., None] - (tau * tau * (3 - 2 * tau) * w) * p3[..., None]
        if step == 0:
            # the normal equations of the handles x = (a, b, c, d), P1 = P0 + t0 (a + ib) and
            # P2 = P3 - t3 (c + id), from the sums of the basis alone (the tangents are unit)
            s11, s12, s22 = (np.broadcast_to(v, p0.shape) for v in
                             (np.sum(b1 * b1, -1), np.sum(b1 * b2, -1), np.sum(b2 * b2, -1)))
            g = np.zeros(p0.shape + (4, 4))
            g[..., 0, 0] = g[..., 1, 1] = s11
            g[..., 2, 2] = g[..., 3, 3] = s22
            g[..., 0, 2] = g[..., 2, 0] = g[..., 1, 3] = g[..., 3, 1] = -s12 * rho.real
            g[..., 0, 3] = g[..., 3, 0] = -s12 * rho.imag
            g[..., 1, 2] = g[..., 2, 1] = s12 * rho.imag
            e1, e2 = np.conj(t0) * np.sum(b1 * y, -1), np.conj(t3) * np.sum(b2 * y, -1)
            r = np.stack([e1.real, e1.imag, -e2.real, -e2.imag], axis=-1)
        else:
            # then the distance along the Bézier's normal at each sample's nearest point counts,
            # the distance along it only a little (squared distance minimisation): the samples
            # may slide along the curve, as the nearest point does
            turn = np.conj(tangent)
            u, v, yt = t0[..., None] * turn, t3[..., None] * turn, y * turn
            # the columns of P1 = P0 + t0 (a + ib), P2 = P3 - t3 (c + id) along the curve (rows
            # :q, weighed by SLIDE) and across it (rows q:), each product written in place
            bu, bv = b1 * SLIDE, b2 * SLIDE
            nbu, nbv, nb2 = -bu, -bv, -b2
            for col, (f, h) in enumerate(((bu, u.real), (nbu, u.imag), (nbv, v.real), (bv, v.imag))):
                np.multiply(f, h, out=design[..., :q, col])
            for col, (f, h) in enumerate(((b1, u.imag), (b1, u.real), (nb2, v.imag), (nb2, v.real))):
                np.multiply(f, h, out=design[..., q:, col])
            target = np.concatenate([yt.real * SLIDE, yt.imag], axis=-1)[..., None]
            across = np.swapaxes(design, -1, -2)
            g = across @ design
            r = (across @ target)[..., 0]
            s11, s22 = g[..., 0, 0], g[..., 2, 2]
        lam = 1e-4 * (s11 + s22) / 2 + 1e-12
        g = g + lam[..., None, None] * np.eye(4)
        r = r + lam[..., None] * hermite_x
        for j, fixed in ((1, fixed0), (3, fixed3)):  # a smooth end's handle stays on the tangent
            g[:, fixed, j, :] = 0.0
            g[:, fixed, :, j] = 0.0
            g[:, fixed, j, j] = 1.0
            r[:, fixed, j] = 0.0
        x = np.linalg.solve(g, r[..., None])[..., 0]
        x[..., 0] = np.where(free0, x[..., 0], np.maximum(x[..., 0], 0.0))  # no handle turned back
        x[..., 2] = np.where(free3, x[..., 2], np.maximum(x[..., 2], 0.0))
        p1 = p0 + t0 * (x[..., 0] + 1j * x[..., 1])
        p2 = p3 - t3 * (x[..., 2] + 1j * x[..., 3])
        ctrl = np.stack([p0, p1, p2, p3], axis=-1)
        tau, tangent, at = _nearest(ctrl, z, tau, tangent=step < reparametrise)  # no refit after the last
        dev = np.max(np.abs(at - z) * w, axis=-1)
        if step == 0:
            best, best_dev = ctrl, dev
        else:  # each segment of each frame keeps its best fit (a refit can also do worse)
            better = dev < best_dev
            best = np.where(better[..., None], ctrl, best)
            best_dev = np.where(better, dev, best_dev)
    return best.reshape(lead + best.shape[1:]), best_dev.reshape(lead + best_dev.shape[1:])


def _unit(d: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """``d / |d|``, or the fallback's direction where ``d`` vanishes."""
    v = np.where(np.abs(d) > 1e-12 * (1 + np.abs(fallback)), d, fallback)
    m = np.abs(v)
    return np.where(m > 0, v / np.where(m > 0, m, 1.0), 1.0)


def _power(ctrl: np.ndarray) -> tuple:
    """Power-basis coefficients ``k0 + k1 t + k2 t^2 + k3 t^3`` of Béziers (..., 4), each (..., 1)."""
    c = ctrl[..., None, :]
    c0, c1, c2, c3 = c[..., 0], c[..., 1], c[..., 2], c[..., 3]
    return c0, 3 * (c1 - c0), 3 * (c2 - 2 * c1 + c0), c3 - 3 * c2 + 3 * c1 - c0


def _nearest(ctrl: np.ndarray, z: np.ndarray, tau: np.ndarray,
             tangent: bool = True) -> tuple[np.ndarray, np.ndarray | None, np.ndarray]:
    """:data:`NEWTON` Newton steps of each parameter ``tau`` (F, S, Q) toward the point of the
    Bézier ``ctrl`` (F, S, 4) nearest ``z``, kept in ``[0, 1]``; and the unit tangent (None
    unless ``tangent``) and the point there."""
    k0, k1, k2, k3 = _power(ctrl)
    for _ in range(NEWTON):
        d2 = 2 * k2 + 6 * tau * k3
        d1 = k1 + tau * (2 * k2 + 3 * tau * k3)
        e = k0 + tau * (k1 + tau * (k2 + tau * k3)) - z
        num = (e * np.conj(d1)).real
        den = (d1 * np.conj(d1)).real + (e * np.conj(d2)).real
        step = np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)
        tau = np.clip(tau - step, 0.0, 1.0)
    at = k0 + tau * (k1 + tau * (k2 + tau * k3))
    if not tangent:
        return tau, None, at
    d1 = k1 + tau * (2 * k2 + 3 * tau * k3)
    return tau, _unit(d1, ctrl[..., None, 3] - ctrl[..., None, 0]), at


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
