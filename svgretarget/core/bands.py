"""Frequency bands and the weights of each (paper eq. 14 for one band, eq. 15 per band).

A band of ``+-w`` gives only four real equations for ``K - 1`` free weights, so each band is
regularised toward the weights of the band before it (the first toward the ``single`` fit of all
frequencies); the solutions are exact (support enumeration, or an affine map per band when only
``sum(w) = 1`` binds), with the trust region ``w >= lower`` where it applies.
"""

from __future__ import annotations

import numpy as np

from . import rowwise
from .fourier import frequencies
from .options import WeightOptions, bound
from .qp import bound_system, solve_weights, within_bound


def default_band_edges(n: int) -> tuple[int, ...]:
    """Upper ``|w|`` of each band: ``+-1`` and ``+-2`` alone, then octaves (3..4, 5..8, ...) up
    to ``N/2``."""
    edges = [1, 2, 4]
    e = 8
    while e < n // 2:
        edges.append(e)
        e *= 2
    edges.append(n // 2)
    return tuple(x for x in edges if x <= n // 2)


def band_index(n: int, edges: tuple[int, ...]) -> np.ndarray:
    """Band of each DFT coefficient (shape ``(n,)``); ``-1`` for the mean ``w = 0``."""
    w = np.abs(frequencies(n))
    idx = np.searchsorted(np.asarray(edges), w, side="left")
    idx = np.minimum(idx, len(edges) - 1)
    idx[w == 0] = -1
    return idx


def _systems(x: np.ndarray, y: np.ndarray, bidx: np.ndarray, nb: int):
    """Per-band normal equations of ``y ~ sum_i w_i x_i`` in real least squares.

    x (K, M) shared by all frames, or (F, K, M) per frame; y (F, M). Returns G (F, nb, K, K)
    (a broadcast view when x is shared) and a (F, nb, K).
    """
    f = y.shape[0]
    k = x.shape[-2]
    if x.ndim == 2:
        g, design = _shared_design(x, bidx, nb)
        return np.broadcast_to(g, (f, nb, k, k)), rowwise.matmul(y, design, real=True).reshape(f, nb, k)
    a = np.empty((f, nb, k))
    g = np.empty((f, nb, k, k))
    for b in range(nb):
        sel = bidx == b
        xb = x[..., sel]
        g[:, b] = np.einsum("fiw,fjw->fij", np.conj(xb), xb).real
        a[:, b] = np.einsum("fiw,fw->fi", np.conj(xb), y[:, sel]).real
    return g, a


def _shared_design(x: np.ndarray, bidx: np.ndarray, nb: int):
    """For keys ``x`` (K, M) shared by all frames: the per-band Gram matrices (nb, K, K) and the
    matrix (M, nb * K) that gives every band's linear terms of frames ``y`` as ``Re(y @ it)``."""
    k = x.shape[0]
    g = np.empty((nb, k, k))
    design = np.zeros((x.shape[1], nb, k), dtype=complex)
    for b in range(nb):
        sel = bidx == b
        xb = x[:, sel]
        g[b] = (np.conj(xb) @ xb.T).real
        design[sel, b] = np.conj(xb).T
    return g, design.reshape(x.shape[1], nb * k)


def _band_scale(gb: np.ndarray, g: np.ndarray, opts: WeightOptions) -> np.ndarray:
    """What a band's pull toward the coarser band is measured against: its own energy
    (``trace(G_b) / K``), but never less than ``floor`` times the energy of all bands. A band in
    which the keys carry next to nothing cannot tell the weights apart (its fit is rounding and
    resampling noise), so there the coarser band's weights hold: a frame equal to a key keeps
    that key's one-hot weights in every band.

    gb (..., K, K); g (..., B, K, K) with the same leading axes.
    """
    k = gb.shape[-1]
    own = np.trace(gb, axis1=-2, axis2=-1) / k
    total = np.trace(g.sum(-3), axis1=-2, axis2=-1) / k
    return np.maximum(own, opts.floor * total)


def _solve_bands(g, a, opts: WeightOptions, method: str, growth=None) -> np.ndarray:
    """Weights (F, B, K) from per-band systems; single collapses the bands into one."""
    f, nb, k, _ = g.shape
    shared = g.strides[0] == 0  # one Gram matrix for every frame (the joint form): keep it so
    kw = dict(max_keys=opts.max_keys, nonneg=opts.nonneg, solver=opts.solver)
    lower = bound(opts, k)
    if shared and not opts.nonneg and (opts.max_keys is None or opts.max_keys >= k):
        return solve_bands_affine(a, band_maps(g[0], opts, method, growth), lower, opts.solver)

    def solve(gb, ab):
        w = solve_weights(gb, ab, **kw)
        return w if lower is None else within_bound(gb, ab, w, lower, opts.solver)

    gsum = np.broadcast_to(g[0].sum(0), (f, k, k)) if shared else g.sum(1)
    single = solve(gsum, a.sum(1))
    if method == "single":
        return single[:, None, :]
    out = np.zeros((f, nb, k))
    prior = single
    for b in range(nb):
        grow = 1.0 if growth is None else growth[b]
        if shared:
            lam0 = opts.regularize * grow * _band_scale(g[0, b], g[0], opts)
            gb = np.broadcast_to(g[0, b] + lam0 * np.eye(k), (f, k, k))
            lam = np.full(f, lam0)
        else:
            lam = opts.regularize * grow * _band_scale(g[:, b], g, opts)
            gb = g[:, b] + lam[:, None, None] * np.eye(k)
        ab = a[:, b] + lam[:, None] * prior
        prior = solve(gb, ab)
        out[:, b] = prior
    return out


def band_maps(g: np.ndarray, opts: WeightOptions, method: str, growth=None) -> list:
    """For one Gram matrix per band shared by all frames and only the constraint ``sum(w) = 1``,
    each band's solution is affine in its linear terms: ``w = a_b @ P + q`` from the inverse of the
    band's KKT matrix. Returns ``[(P, q, lam, G)]``: first the all-band (``single``) map, then one
    per band with its pull ``lam`` toward the band before and its regularised Gram matrix ``G``
    (for the rows a trust region must solve again), then ``G``'s
    :func:`~svgretarget.core.qp.bound_system` for them: ``[(P, q, lam, G, system)]``.

    g (nb, K, K).
    """
    nb, k, _ = g.shape

    def affine(gb, lam):
        system = bound_system(gb)  # its KKT matrix has the ridge of solve_weights: both paths agree
        inv = np.linalg.inv(system[1])
        return inv[:k, :k].T, inv[:k, k], lam, gb, system

    maps = [affine(g.sum(0), 0.0)]
    if method == "single":
        return maps
    for b in range(nb):
        lam = opts.regularize * (1.0 if growth is None else growth[b]) * _band_scale(g[b], g, opts)
        maps.append(affine(g[b] + lam * np.eye(k), lam))
    return maps


def solve_bands_affine(a: np.ndarray, maps: list, lower: float | None = None,
                       solver: str = "enumerate", active: list | None = None) -> np.ndarray:
    """Weights (F, B, K) from linear terms ``a`` (F, nb, K) and :func:`band_maps`: the same
    answer as :func:`_solve_bands` for shared, equality-only systems, one product per band. With
    ``lower``, the rows that leave the trust region ``w >= lower`` are solved again under it.

    ``active``, a list with one entry per map (``None`` or a bool array (F, K)), gives the weights
    each solve starts holding at the bound (see :func:`~svgretarget.core.qp.within_bound`), and is
    updated in place to those held in its solution: passed from one alternation to the next (the
    same rows, little changed), it lets most rows end in one active-set round."""

    def solve(i, lin, p, q, g, system):
        w = rowwise.matmul(lin, p) + q
        if lower is None:
            return w
        w = within_bound(g, lin, w, lower, solver, None if active is None else active[i], system)  # g shared
        if active is not None:
            active[i] = w <= lower
        return w

    p, q, _, g, system = maps[0]
    prior = solve(0, a.sum(1), p, q, g, system)
    if len(maps) == 1:
        return prior[:, None, :]
    out = np.empty(a.shape)
    for b, (p, q, lam, g, system) in enumerate(maps[1:]):
        prior = solve(b + 1, a[:, b] + lam * prior, p, q, g, system)
        out[:, b] = prior
    return out


def shrink_bands(w: np.ndarray, a: np.ndarray, g: np.ndarray, energy: np.ndarray, equations: int,
                 strength: float) -> np.ndarray:
    """Shrink each band's departure from the band before it by the evidence for it.

    A band's own weights lower its residual by ``gain = d' G_b d`` (``d``: the departure from the
    coarser band's weights, for the normal equations of that band). Fitting ``K - 1`` free
    weights to noise alone lowers it by about ``sigma^2 (K - 1)``, with ``sigma^2`` the noise per
    real equation, estimated per frame from the finest band's residual (that band is pulled hard
    toward the coarser weights, so what it leaves is mostly noise). The departure is scaled by
    ``max(0, 1 - strength sigma^2 (K - 1) / gain)`` (a James-Stein-like factor): kept where the
    band explains far more than noise would, let go toward the coarser band where it does not.
    The weights still sum to 1 and stay ``>= 0`` if they were.

    Parameters
    ----------
    w : ndarray, shape (F, B, K)
        Band weights; band 0 is left as it is.
    a : ndarray, shape (F, B, K)
        The bands' linear terms.
    g : ndarray, shape (B, K, K)
        The bands' Gram matrices (shared by the frames).
    energy : ndarray, shape (F, B)
        Each band's energy of the frame, ``||y_b||^2``.
    equations : int
        Real equations of the finest band (twice its coefficients).
    strength : float
        0 leaves the weights as they are.
    """
    f, nb, k = w.shape
    if strength <= 0 or nb < 2:
        return w
    top = nb - 1
    wt = w[:, top]
    rss = energy[:, top] - 2 * np.sum(a[:, top] * wt, -1) + np.sum(rowwise.matmul(wt, g[top]) * wt, -1)
    sigma2 = np.maximum(rss, 0.0) / max(1, equations - (k - 1))
    out = w.copy()
    prior = w[:, 0]
    for b in range(1, nb):
        d = w[:, b] - prior
        gain = np.sum(rowwise.matmul(d, g[b]) * d, -1)
        with np.errstate(divide="ignore", invalid="ignore"):
            keep = np.clip(1.0 - strength * sigma2 * (k - 1) / gain, 0.0, 1.0)
        keep = np.where(gain > 0, keep, 0.0)
        out[:, b] = prior + keep[:, None] * d
        prior = out[:, b]
    return out


def blend(keys: np.ndarray, weights: np.ndarray, bidx: np.ndarray, per_frame: bool = False) -> np.ndarray:
    """Band-wise blend of key descriptors.

    Parameters
    ----------
    keys : complex ndarray, shape (K, ..., N), or (F, K, ..., N) with ``per_frame``
        Key descriptors (extra axes, e.g. parts, are carried along).
    weights : ndarray, shape (F, B, K)
    bidx : ndarray, shape (N,)
        From :func:`band_index`; the mean ``w = 0`` takes the first band's weights.

    Returns
    -------
    complex ndarray, shape (F, ..., N)
    """
    per_w = weights[:, np.maximum(bidx, 0), :]  # (F, N, K)
    if per_frame:
        return np.einsum("fwk,fk...w->f...w", per_w, keys)
    return np.einsum("fwk,k...w->f...w", per_w, keys)
