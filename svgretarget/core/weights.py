"""The non-rigid part of the motion: key-shape weights on Fourier descriptors (sections 2.3, 3.2).

Three methods:

* ``nearest``: the single key that fits the frame best under a similarity.
* ``single``: one weight vector fitted on all frequencies at once (eq. 14, as Bregler et al.).
* ``multiscale``: one weight vector per frequency band, coarse to fine (eq. 15). Each band is
  regularised toward the weights of the band before it (the first toward the ``single`` fit),
  because a band of ``+-w`` gives only four real equations for ``K - 1`` free weights.

And two ways to hold the rigid part:

* ``joint`` (default): one similarity for the frame, fitted jointly with the weights by
  alternation (weights for a fixed similarity, then the similarity of the fixed blend, ...).
* per key (``joint=False``, the paper's outline): the frame's similarity to each key separately;
  the blend is then of the keys each posed by its own similarity.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from .fourier import best_shift, frequencies, shift, truncate
from .qp import RIDGE, solve_weights, within_bound
from .similarity import SimilarityFit, fourier_similarity, local_similarity, turned_similarity
from .track import TrackOptions, choose, unary_costs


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


@dataclass(frozen=True)
class WeightOptions:
    """How weights are fitted; see the module docstring."""

    method: str = "multiscale"  # nearest | single | multiscale
    max_keys: int | None = None  # J
    nonneg: bool = False
    regularize: float = 0.05
    joint: bool = True
    iterations: int = 4
    solver: str = "enumerate"
    band_edges: tuple[int, ...] | None = None
    starts: int | None = None  # joint form: how many of the best-fitting starts to keep
    coarse: int = 64  # joint multiscale: samples of the low-passed copy the rigid basin is chosen on
    growth: float = 1.0  # the pull toward the coarser band grows as (band's top |w|) ** growth
    shrink: float = 200.0  # joint form: band departures shrunk by their evidence (see shrink_bands)
    floor: float = 1e-3  # a band's pull toward the coarser band is at least relative to this share of all
    lower: float | None = -0.25  # trust region: every weight >= lower (None: unbounded); see bound()
    track: TrackOptions | None = TrackOptions()  # frames are a sequence (None: independent poses)


def bound(opts: WeightOptions, k: int) -> float | None:
    """The trust region's lower bound on each weight, or None where it does not apply: with
    ``nonneg`` (the solver bounds at 0 itself) and with ``J < K`` (a J-sparse vector and a bound
    below 0 do not mix: the substitution that solves the bound moves the zeros)."""
    if opts.nonneg or opts.lower is None or (opts.max_keys is not None and opts.max_keys < k):
        return None
    return min(0.0, float(opts.lower))


@dataclass(frozen=True)
class Fit:
    """Captured motion of a batch of frames, in arrays.

    Attributes
    ----------
    weights : ndarray, shape (F, B, K)
        Key weights of each frequency band (``B = 1`` for ``nearest`` and ``single``).
    band_edges : tuple of int, length B
        Upper ``|w|`` of each band.
    scale : complex ndarray, shape (F, K)
        Complex scale of the similarity applied to each key (all equal in the joint form).
    translation : complex ndarray, shape (F, K)
    shift : ndarray, shape (F, K)
        Start-point shift of the source keys' main part (a parametrisation detail: not applied to
        targets).
    error : ndarray, shape (F,)
        Relative squared descriptor error of the fitted source model, ``||V - model||^2/||V||^2``.
    """

    weights: np.ndarray
    band_edges: tuple[int, ...]
    scale: np.ndarray
    translation: np.ndarray
    shift: np.ndarray
    error: np.ndarray = field(default_factory=lambda: np.zeros(0))
    part_shift: np.ndarray | None = None  # (F, P) start shift of each source part (joint form)

    def take(self, rows: slice) -> "Fit":
        """The fit of some frames (rows)."""
        return dataclasses.replace(self, weights=self.weights[rows], scale=self.scale[rows],
                                   translation=self.translation[rows], shift=self.shift[rows],
                                   error=self.error[rows] if self.error.size else self.error,
                                   part_shift=None if self.part_shift is None else self.part_shift[rows])


def _systems(x: np.ndarray, y: np.ndarray, bidx: np.ndarray, nb: int):
    """Per-band normal equations of ``y ~ sum_i w_i x_i`` in real least squares.

    x (K, M) shared by all frames, or (F, K, M) per frame; y (F, M). Returns G (F, nb, K, K)
    (a broadcast view when x is shared) and a (F, nb, K).
    """
    f = y.shape[0]
    k = x.shape[-2]
    if x.ndim == 2:
        g, design = _shared_design(x, bidx, nb)
        return np.broadcast_to(g, (f, nb, k, k)), (y @ design).real.reshape(f, nb, k)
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
    (for the rows a trust region must solve again).

    g (nb, K, K).
    """
    nb, k, _ = g.shape

    def affine(gb, lam):
        s0 = np.trace(gb) / k  # the ridge of solve_weights, so both paths agree
        kkt = np.zeros((k + 1, k + 1))
        kkt[:k, :k] = gb + RIDGE * (s0 if s0 > 0 else 1.0) * np.eye(k)
        kkt[:k, k] = kkt[k, :k] = 1.0
        inv = np.linalg.inv(kkt)
        return inv[:k, :k].T, inv[:k, k], lam, gb

    maps = [affine(g.sum(0), 0.0)]
    if method == "single":
        return maps
    for b in range(nb):
        lam = opts.regularize * (1.0 if growth is None else growth[b]) * _band_scale(g[b], g, opts)
        maps.append(affine(g[b] + lam * np.eye(k), lam))
    return maps


def solve_bands_affine(a: np.ndarray, maps: list, lower: float | None = None,
                       solver: str = "enumerate") -> np.ndarray:
    """Weights (F, B, K) from linear terms ``a`` (F, nb, K) and :func:`band_maps`: the same
    answer as :func:`_solve_bands` for shared, equality-only systems, one product per band. With
    ``lower``, the rows that leave the trust region ``w >= lower`` are solved again under it."""

    def solve(lin, p, q, g):
        w = lin @ p + q
        if lower is None:
            return w
        return within_bound(np.broadcast_to(g, (lin.shape[0],) + g.shape), lin, w, lower, solver)

    p, q, _, g = maps[0]
    prior = solve(a.sum(1), p, q, g)
    if len(maps) == 1:
        return prior[:, None, :]
    out = np.empty(a.shape)
    for b, (p, q, lam, g) in enumerate(maps[1:]):
        prior = solve(a[:, b] + lam * prior, p, q, g)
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
    rss = energy[:, top] - 2 * np.sum(a[:, top] * wt, -1) + np.sum((wt @ g[top]) * wt, -1)
    sigma2 = np.maximum(rss, 0.0) / max(1, equations - (k - 1))
    out = w.copy()
    prior = w[:, 0]
    for b in range(1, nb):
        d = w[:, b] - prior
        gain = np.sum((d @ g[b]) * d, -1)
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


def _rel_error(v, model):
    vc = v.copy()
    vc[:, 0] = 0
    d = vc - model
    d[:, 0] = 0
    den = np.sum(np.abs(vc) ** 2, -1)
    return np.sum(np.abs(d) ** 2, -1) / np.where(den > 0, den, 1.0)


def _rigid_parts(v, b, s, m, rounds: int = 3):
    """Shared complex scale and per-part start shifts of blends ``b`` onto frames ``v``.

    v, b (F, P, N) with relative means in slot 0; s (F,); m (F, P). Coordinate ascent: each
    part's shift for the current rotation (all shifts scored by one FFT), then the scale in
    closed form, ``s = sum_p <shift(b_p, m_p), v_p> / sum_p ||b_p||^2``.
    """
    bc = b.copy()
    bc[..., 0] = 0
    energy = np.sum(np.abs(b) ** 2, axis=(-1, -2))
    for _ in range(rounds):
        vc = v.copy()
        vc[..., 0] = 0
        m, _ = best_shift(np.conj(vc) * (s[:, None, None] * bc), mode="real")
        num = np.sum(np.conj(shift(b, m)) * v, axis=(-1, -2))
        s = num / np.where(energy > 0, energy, 1.0)
    return s, m


def distinct_starts(order: np.ndarray, scale: np.ndarray, count: int, apart: float = np.radians(20.0)) -> np.ndarray:
    """The first ``count`` candidates of each frame in ``order`` whose rotations are at least
    ``apart`` from those already taken (then the best of the rest, if too few are distinct).

    Several keys' candidates usually sit in one rotation basin; were the starts taken by rank
    alone, a near-symmetric body could fill every start with its turned basin and leave the
    right one out, so that no tracking could find it.

    Parameters
    ----------
    order : ndarray of int, shape (F, C)
        Candidates, best first.
    scale : complex ndarray, shape (F, C)
        Their complex scales.

    Returns
    -------
    ndarray of int, shape (F, min(count, C))
    """
    f, c = order.shape
    count = min(count, c)
    rows = np.arange(f)
    turn = np.angle(scale[rows[:, None], order])  # in rank order
    taken = np.zeros((f, c), dtype=bool)
    n_taken = np.zeros(f, dtype=int)
    for j in range(c):
        near = taken[:, :j] & (np.abs(np.angle(np.exp(1j * (turn[:, :j] - turn[:, j:j + 1])))) < apart)
        take = (n_taken < count) & ~near.any(1)
        taken[:, j] = take
        n_taken += take
    # too few distinct: fill with the best of the rest, in rank order
    for j in range(c):
        take = (n_taken < count) & ~taken[:, j]
        taken[:, j] |= take
        n_taken += take
    pos = np.argsort(~taken, axis=1, kind="stable")[:, :count]  # taken ones, in rank order
    return np.take_along_axis(order, pos, 1)


def fit_weights(
    frames: np.ndarray,
    keys: np.ndarray,
    similarity: SimilarityFit | None,
    opts: WeightOptions = WeightOptions(),
    start: Fit | None = None,
    core: slice | None = None,
) -> Fit:
    """Capture the motion of frames as similarities and key weights.

    Parameters
    ----------
    frames : complex ndarray, shape (F, N) or (F, P, N)
        Frame descriptors, one row per source contour (part) when there are several.
    keys : complex ndarray, shape (K, N) or (K, P, N)
        Registered source key descriptors, parts in the frames' order; part 0 is the main one.
    similarity : SimilarityFit
        Frame-to-key similarities of the main part, shapes (F, K * candidates): the starting
        points (joint form) or the similarities used as they are (per-key form).
    opts : WeightOptions
    start : Fit, optional
        Joint form: start the alternation from this fit's similarity and part shifts alone
        (``similarity`` is then not used), e.g. to refit after re-parametrising the frames.
    core : slice, optional
        The frames to fit and return; the others (a sequence's neighbours) only help choose the
        rigid basins along the sequence (see :mod:`svgretarget.core.track`). Default: all.

    Returns
    -------
    Fit

    Notes
    -----
    With several parts the character is fitted as a whole: one similarity and one weight vector
    per band for all parts, each part with its own start shift; the parts' means relative to the
    character's mean count as shape (in the first band). ``nearest`` and the per-key form use the
    main part alone.
    """
    v = np.asarray(frames, dtype=complex)
    s_keys = np.asarray(keys, dtype=complex)
    if v.ndim == 2:
        v = v[:, None, :]
    if s_keys.ndim == 2:
        s_keys = s_keys[:, None, :]
    f, parts, n = v.shape
    k = s_keys.shape[0]
    edges = tuple(opts.band_edges) if opts.band_edges else default_band_edges(n)
    edges = tuple(e for e in edges if e < n // 2) + (n // 2,)
    bidx = band_index(n, edges)
    method = opts.method
    if method not in ("nearest", "single", "multiscale"):
        raise ValueError(f"unknown weight method {method!r}")
    nb = len(edges) if method == "multiscale" else 1
    bidx_fit = bidx if method == "multiscale" else np.where(bidx >= 0, 0, -1)
    out_edges = edges if nb > 1 else (n // 2,)
    growth = np.asarray(edges, dtype=float) ** opts.growth
    if core is not None and (method == "nearest" or not opts.joint or start is not None):
        # each frame on its own here: the others have nothing to say
        v, similarity, core = v[core], None if similarity is None else similarity.take(core), None
        f = v.shape[0]
    rows = np.arange(f)

    if method == "nearest" or not opts.joint:
        similarity = similarity.best_per_key()
        v1, k1 = v[:, 0], s_keys[:, 0]
        vc = v1.copy()
        vc[:, 0] = 0
        kc = k1.copy()
        kc[:, 0] = 0
        best = np.argmin(similarity.residual, axis=1)
        common = np.repeat(similarity.shift[rows, best][:, None], k, 1)
    if method == "nearest":
        w = np.zeros((f, 1, k))
        w[rows, 0, best] = 1.0
        sc = np.repeat(similarity.scale[rows, best][:, None], k, 1)
        tr = np.repeat(similarity.translation[rows, best][:, None], k, 1)
        model = sc[:, :1] * shift(k1[best], common[:, 0])
        return Fit(w, (n // 2,), sc, tr, common, _rel_error(v1, model))

    if not opts.joint:
        # the keys are registered to one another, so the frame has one start point for all of
        # them: take the best-fitting key's shift, keep each key's own rotation and scale
        posed = similarity.scale[..., None] * shift(kc[None], common)  # (F, K, N)
        g, a = _systems(posed, vc, bidx_fit, nb)
        w = _solve_bands(g, a, opts, method, growth)
        model = blend(posed, w, bidx_fit, per_frame=True)
        model[:, 0] = 0
        return Fit(w, out_edges, similarity.scale, similarity.translation, common, _rel_error(v1, model))

    if start is not None:
        similarity = SimilarityFit(start.scale[:, :1], start.translation[:, :1], start.part_shift[:, :1],
                                   np.zeros((f, 1)))
        start_part_shift = start.part_shift
    elif method == "multiscale" and (similarity.scale.shape[1] > 1 and opts.starts != 1):
        # choose the rigid motion with the stiffer single-band model: per-band freedom can make a
        # wrongly turned start look as good as the right one. The choice of basin needs only the
        # coarse shape, so it runs on a low-passed copy (|w| < coarse/2), shifts scaled to match.
        small = min(n, opts.coarse)
        ratio = small / n
        coarse_sim = SimilarityFit(similarity.scale, similarity.translation, similarity.shift * ratio,
                                   similarity.residual, similarity.candidates)
        rigid = fit_weights(truncate(v, small), truncate(s_keys, small), coarse_sim,
                            dataclasses.replace(opts, method="single", iterations=min(opts.iterations, 3),
                                                band_edges=None))
        if core is not None:  # the basins are chosen along the whole window; only the core goes on
            rigid, v, core = rigid.take(core), v[core], None
            f = v.shape[0]
            rows = np.arange(f)
        similarity = SimilarityFit(rigid.scale, rigid.translation, rigid.part_shift[:, :1].repeat(k, 1) / ratio,
                                   np.zeros((f, k)))
        start_part_shift = rigid.part_shift / ratio
    else:
        start_part_shift = None
    # from a chosen basin (a refit, or the basin chosen on the coarse copy) the similarity only
    # moves locally: a search over every shift could leave the basin the sequence chose
    local = True
    if start_part_shift is not None:
        opts = dataclasses.replace(opts, starts=1)

    # parts' means relative to the character's mean: shape, not translation
    vr = v.copy()
    vr[..., 0] -= v[..., 0].mean(axis=1, keepdims=True)
    kr = s_keys.copy()
    kr[..., 0] -= s_keys[..., 0].mean(axis=1, keepdims=True)
    flat_idx = np.tile(bidx_fit, parts)
    if parts > 1:
        flat_idx[::n] = 0  # relative means join the coarsest band
    kflat = kr.reshape(k, parts * n)

    # Alternation from every start (a local method: one start can land in the wrong basin when
    # the keys differ a lot); the start whose fit leaves the least error wins.
    n_starts = similarity.scale.shape[1]
    starts = min(n_starts, opts.starts) if opts.starts else n_starts
    # the best-fitting starts first; among equal fits (a round outline) the least turned
    rank = similarity.residual if opts.track is None else unary_costs(similarity.residual, similarity.scale, opts.track)
    order = distinct_starts(np.argsort(rank, axis=1, kind="stable"), similarity.scale, starts)  # (F, S)
    s = similarity.scale[rows[:, None], order].ravel()
    m = np.repeat(similarity.shift[rows[:, None], order].ravel()[:, None], parts, 1)
    vrr = np.repeat(vr, starts, axis=0)
    if start_part_shift is not None:
        m = np.repeat(start_part_shift, starts, axis=0)
    elif parts > 1:
        b0 = np.repeat(kr[None, 0], vrr.shape[0], axis=0)
        s, m = _rigid_parts(vrr, b0, s, m)
    g0, design = _shared_design(kflat, flat_idx, nb)  # the keys do not change: once per fit
    g = np.broadcast_to(g0, (vrr.shape[0],) + g0.shape)
    maps = band_maps(g0, opts, method, growth) if not opts.nonneg and (
        opts.max_keys is None or opts.max_keys >= k) else None
    mix = np.conj(design).T  # blend(kflat, w, flat_idx) as one product (kflat is 0 where idx is -1)
    # each band's energy of the frame as one product; the finest band's real equations
    member = (flat_idx[:, None] == np.arange(nb)[None, :]).astype(float)  # (P N, nb)
    shrink = opts.shrink if nb > 1 and (opts.max_keys is None or opts.max_keys >= k) else 0.0
    for it in range(opts.iterations + 1):
        u = shift(vrr, -m) / s[:, None, None]
        a = (u.reshape(-1, parts * n) @ design).real.reshape(-1, nb, k)
        w = solve_bands_affine(a, maps, bound(opts, k), opts.solver) if maps else _solve_bands(
            g, a, opts, method, growth)
        if shrink:
            flat = u.reshape(-1, parts * n)
            energy = (flat.real**2 + flat.imag**2) @ member
            w = shrink_bands(w, a, g0, energy, int(2 * member[:, -1].sum()), shrink)
        if it == opts.iterations:
            break
        b = (w.reshape(-1, nb * k) @ mix).reshape(-1, parts, n)
        if parts == 1:
            if local:
                s, m0 = local_similarity(vrr[:, 0], b[:, 0], m[:, 0])
                m = m0[:, None]
            else:
                refit = fourier_similarity(vrr[:, 0], b, refine=1)
                s, m = refit.scale[:, 0], refit.shift
        else:
            s, m = _rigid_parts(vrr, b, s, m)
    b = blend(kflat, w, flat_idx).reshape(-1, parts, n)
    model = s[:, None, None] * shift(b, m)
    d = vrr - model
    den = np.sum(np.abs(vrr) ** 2, axis=(-1, -2))  # slot 0 holds the relative means: shape too
    err = (np.sum(np.abs(d) ** 2, axis=(-1, -2)) / np.where(den > 0, den, 1.0)).reshape(f, starts)
    mean_b = blend(s_keys[..., 0], w, np.zeros(parts, dtype=int)).mean(axis=1)
    t = np.repeat(v[..., 0].mean(axis=1), starts) - s * mean_b
    # one start per frame: along the sequence (Viterbi, see core.track), or each frame's best
    pick = choose(err, s.reshape(f, starts), w[:, 0].reshape(f, starts, k), opts.track)
    err = err[rows, pick]
    pick = pick + starts * rows
    w, s, m, t = w[pick], s[pick], m[pick], t[pick]
    if starts > 1 and opts.track is not None and opts.track.smoothness > 0 and f > 1:
        w, s, m, t, err = _bridge_jumps(v, s_keys, opts, (w, s, m, t, err))
    if core is not None:
        w, s, m, t, err = (x[core] for x in (w, s, m, t, err))
    return Fit(
        w,
        out_edges,
        np.repeat(s[:, None], k, 1),
        np.repeat(t[:, None], k, 1),
        np.repeat(m[:, :1], k, 1),
        err,
        m,
    )


#: A turn between neighbouring frames' chosen hypotheses past which the frames around it also
#: try the other side's rotation (radians); and the longest run of frames between two such turns
#: that is tried as a whole (a short excursion into another basin, not a real change of motion).
JUMP = np.radians(30.0)
RUN = 12
#: A chunk whose path turns that much between more than this share of neighbours is not moving
#: smoothly: its frames are independent poses, and bridging would only cost time.
MOSTLY = 0.25


def _bridging_rotations(theta: np.ndarray, jump: np.ndarray) -> np.ndarray:
    """The rotation each frame should also try (NaN: none), from the chosen rotations ``theta``
    (F,) and the turns ``jump`` (F - 1,) between neighbours: a run of at most :data:`RUN` frames
    between turns tries the rotations its two sides suggest (interpolated between them, or the
    one side's where it starts or ends the chunk); a longer run, at each end its neighbour's."""
    f = theta.size
    want = np.full(f, np.nan)
    ends = [-1, *np.nonzero(jump)[0].tolist(), f - 1]
    for a, b in zip(np.array(ends[:-1]) + 1, ends[1:]):  # the run a..b, turns before a and after b
        left = theta[a - 1] if a > 0 else None
        right = theta[b + 1] if b < f - 1 else None
        if b - a + 1 > RUN:
            if left is not None:
                want[a] = left
            if right is not None:
                want[b] = right
        elif left is not None and right is not None:
            u = (np.arange(a, b + 1) - (a - 1)) / (b + 2 - a)
            want[a:b + 1] = left + u * np.angle(np.exp(1j * (right - left)))
        elif left is not None or right is not None:
            want[a:b + 1] = left if left is not None else right
    return want


def _bridge_jumps(v, s_keys, opts: WeightOptions, chosen):
    """Where the chosen path turns by more than :data:`JUMP` between two frames, the frames around
    the turn also start from the rotation their neighbours suggest (every key, start point fitted
    so turned; see :func:`_bridging_rotations`), and the path is chosen again with those fits as
    one more hypothesis.

    A near-symmetric body has as many rotation basins as symmetries; a frame's own best peaks can
    leave the right one out, and then no path can keep to it. The neighbours' rotation is the
    start the sequence itself suggests. ``chosen``: the per-frame arrays (w, s, m, t, err).
    """
    w, s, m, t, err = chosen
    f = v.shape[0]
    jump = np.abs(np.angle(s[1:] / s[:-1])) > JUMP
    if not jump.any() or jump.mean() > MOSTLY:
        return chosen  # no turn to bridge, or not a smooth sequence (independent poses, a fast spin)
    want = _bridging_rotations(np.angle(s), jump)
    sub = np.nonzero(~np.isnan(want))[0]
    if sub.size == 0:
        return chosen
    turned = turned_similarity(v[sub, 0], s_keys[:, 0], want[sub])
    extra = fit_weights(v[sub], s_keys, turned, dataclasses.replace(opts, track=None, starts=None))
    # the hypotheses again: the one chosen, and the bridging one where there is one
    e2 = np.stack([err, np.full(f, np.inf)], 1)
    e2[sub, 1] = extra.error
    s2 = np.stack([s, s], 1)
    s2[sub, 1] = extra.scale[:, 0]
    w2 = np.stack([w[:, 0], w[:, 0]], 1)
    w2[sub, 1] = extra.weights[:, 0]
    pick = choose(e2, s2, w2, opts.track)
    take = sub[pick[sub] == 1]
    if take.size == 0:
        return chosen
    w, s, m, t, err = (x.copy() for x in chosen)
    pos = np.searchsorted(sub, take)
    w[take], s[take], m[take] = extra.weights[pos], extra.scale[pos, 0], extra.part_shift[pos]
    t[take], err[take] = extra.translation[pos, 0], extra.error[pos]
    return w, s, m, t, err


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


def reparametrise_series(frames: np.ndarray, model: np.ndarray | None, cutoff: int | None = None,
                         oversample: int = 4) -> np.ndarray:
    """Resample frames, given as descriptors, with the arc-length spacing of their fitted model
    (``model=None``: evenly, by the arc length of the frame's own low-passed outline).

    Like :func:`reparametrise`, but arc length is measured on the frame's series low-passed to
    ``|w| <= cutoff`` (default ``N/4``), so that noise on the outline does not bend the new
    spacing, and the new samples are taken from the full series.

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
