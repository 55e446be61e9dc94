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

from . import rowwise
from .bands import (_shared_design, _solve_bands, _systems, band_index, band_maps, blend, default_band_edges,
                    shrink_bands, solve_bands_affine)
from .fourier import best_shift, shift, shift_by, shift_phasors, truncate
from .options import WeightOptions, bound
from .similarity import SimilarityFit, local_similarity, turned_similarity
from .track import TrackOptions, choose, neighbours, unary_costs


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
    part_shift : ndarray, shape (F, P), optional
        Start shift of each source part (joint form).
    margin : ndarray, shape (F,)
        How far the chosen reading (rotation basin) is ahead of its best rival, along the
        sequence (:func:`svgretarget.core.track.margins`): ``log`` of an error ratio; ``inf``
        where no rival was fitted.
    """

    weights: np.ndarray
    band_edges: tuple[int, ...]
    scale: np.ndarray
    translation: np.ndarray
    shift: np.ndarray
    error: np.ndarray = field(default_factory=lambda: np.zeros(0))
    part_shift: np.ndarray | None = None
    margin: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def take(self, rows: slice) -> "Fit":
        """The fit of some frames (rows)."""
        return dataclasses.replace(self, weights=self.weights[rows], scale=self.scale[rows],
                                   translation=self.translation[rows], shift=self.shift[rows],
                                   error=self.error[rows] if self.error.size else self.error,
                                   part_shift=None if self.part_shift is None else self.part_shift[rows],
                                   margin=self.margin[rows] if self.margin.size else self.margin)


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


#: A frame whose relative squared error against a key, under the best similarity, is below this
#: equals that key: its reading is that key, one-hot (0.3% of its size, root mean square).
KEY_MATCH = 1e-5


def key_turns(similarity: SimilarityFit, match: float = KEY_MATCH) -> tuple[np.ndarray, np.ndarray]:
    """The key each frame equals up to a similarity, and that similarity's rotation.

    Where several keys (or start points) fit exactly, e.g. two keys that a quarter turn maps
    onto each other, the least turned reading is taken: ties go to the keys' own orientation.

    Returns
    -------
    key : ndarray of int, shape (F,)
        -1 where the frame equals no key.
    turn : ndarray, shape (F,)
        Radians; NaN where the frame equals no key.
    """
    turn = np.angle(similarity.scale)
    exact = similarity.residual < match
    col = np.argmin(np.where(exact, np.abs(turn), np.inf), axis=1)
    rows = np.arange(col.size)
    hit = exact[rows, col]
    key = np.where(hit, col // max(similarity.candidates, 1), -1)
    return key, np.where(hit, turn[rows, col], np.nan)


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
    kept = np.zeros((f, count))  # the rotations taken so far, in the first n_taken slots
    slots = np.arange(count)
    for j in range(c):
        if n_taken.min() >= count:  # every frame has its starts: the rest take nothing
            break
        near = (np.abs(np.angle(np.exp(1j * (kept - turn[:, j:j + 1])))) < apart) & (slots < n_taken[:, None])
        take = (n_taken < count) & ~near.any(1)
        taken[:, j] = take
        kept[take, n_taken[take]] = turn[take, j]
        n_taken += take
    # too few distinct: fill with the best of the rest, in rank order
    for j in range(c):
        if n_taken.min() >= count:
            break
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

    # frames equal to a key (up to a similarity): their reading is that key
    match_key, match_turn = key_turns(similarity) if similarity is not None and start is None else (None, None)
    margin = None
    if method == "nearest" or not opts.joint:
        # each key's best fit; among fits alike (a key turned half way round), the least turned
        similarity = similarity.best_per_key(unary_costs(similarity.residual, similarity.scale, TrackOptions(key=0.0)))
        v1, k1 = v[:, 0], s_keys[:, 0]
        vc = v1.copy()
        vc[:, 0] = 0
        kc = k1.copy()
        kc[:, 0] = 0
        # the best fit; among fits alike (two keys a quarter turn apart), the least turned
        best = np.argmin(unary_costs(similarity.residual, similarity.scale, TrackOptions(key=0.0)), axis=1)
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
            rigid, v = rigid.take(core), v[core]
            match_key, match_turn, core = match_key[core], match_turn[core], None
            f = v.shape[0]
            rows = np.arange(f)
        margin = rigid.margin
        similarity = SimilarityFit(rigid.scale, rigid.translation, rigid.part_shift[:, :1].repeat(k, 1) / ratio,
                                   np.zeros((f, k)))
        start_part_shift = rigid.part_shift / ratio
    else:
        start_part_shift = None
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

    # Alternation from several starts (a local method: one start can land in the wrong basin when
    # the keys differ a lot); which one each frame keeps is chosen at the end (core.track).
    n_starts = similarity.scale.shape[1]
    starts = min(n_starts, opts.starts) if opts.starts else n_starts
    # the best-fitting starts first; among equal fits (a round outline) the least turned
    rank = similarity.residual if opts.track is None else unary_costs(similarity.residual, similarity.scale, opts.track,
                                                                      match_turn)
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
    active = [None] * len(maps) if maps else None  # the trust region's active sets, round to round
    for it in range(opts.iterations + 1):
        # eq. 15 (eq. 14 with one band): each band's weights for the similarity held fixed, by
        # least squares against the frame brought back to the keys' pose and parametrisation
        e = shift_phasors(m, n)  # for the shift back here, the local similarity and the model
        u = shift_by(vrr, e, back=True) / s[:, None, None]
        a = rowwise.matmul(u.reshape(-1, parts * n), design, real=True).reshape(-1, nb, k)
        w = solve_bands_affine(a, maps, bound(opts, k), opts.solver, active) if maps else _solve_bands(
            g, a, opts, method, growth)
        if shrink:
            flat = u.reshape(-1, parts * n)
            energy = rowwise.matmul(flat.real**2 + flat.imag**2, member)
            w = shrink_bands(w, a, g0, energy, int(2 * member[:, -1].sum()), shrink)
        if it == opts.iterations:
            break
        # section 3.1, one similarity for the frame: that of the blend held fixed, moved only
        # locally from the start's basin (a search over every shift could leave the basin the
        # sequence is to choose between)
        b = rowwise.matmul(w.reshape(-1, nb * k), mix).reshape(-1, parts, n)
        if parts == 1:
            s, m0 = local_similarity(vrr[:, 0], b[:, 0], m[:, 0], e[:, 0])
            m = m0[:, None]
        else:
            s, m = _rigid_parts(vrr, b, s, m)
    err, t = _model_error(v, vrr, s_keys, kflat, flat_idx, w, s, e)
    err = err.reshape(f, starts)
    # one start per frame: along the sequence (Viterbi, see core.track), or each frame's best
    tracked = opts.track is not None and opts.track.smoothness > 0 and f > 1
    # one hypothesis a frame (a refit from a chosen basin) leaves nothing to choose along the sequence
    near = neighbours(v[:, 0], opts.track) if tracked and starts > 1 else None
    hyps = (err, s.reshape(f, starts), w.reshape((f, starts) + w.shape[1:]), m.reshape((f, starts) + m.shape[1:]),
            t.reshape(f, starts))
    if near is not None and _independent_poses(hyps[0], hyps[1], near, opts.track, match_turn):
        near = None  # the old capped transitions: frames not moving smoothly still allowed to jump
    if starts > 1 and near is not None:
        hyps = _complete_runs(v, s_keys, opts, hyps, near, match_turn)
    err, s, w, m, t = hyps
    pick, chosen_margin = choose(err, s, w[:, :, 0], opts.track, near, match_turn)
    if margin is None:
        margin = chosen_margin
    err, s, w, m, t = (x[rows, pick] for x in hyps)
    if match_key is not None:
        w, t, err = _one_hot_matches(v, s_keys, kflat, flat_idx, (w, s, m, t, err), match_key, match_turn)
    if core is not None:
        w, s, m, t, err, margin = (x[core] for x in (w, s, m, t, err, margin))
    return Fit(
        w,
        out_edges,
        np.repeat(s[:, None], k, 1),
        np.repeat(t[:, None], k, 1),
        np.repeat(m[:, :1], k, 1),
        err,
        m,
        margin,
    )


def _model_error(v, vr, s_keys, kflat, flat_idx, w, s, e):
    """Relative squared error and translation of the fits ``w`` (R, B, K), ``s`` (R,) at start
    phasors ``e`` (R, P, N) against the frames ``vr`` (R, P, N, relative part means in slot 0);
    ``v`` (F, P, N) the frames themselves, ``R`` a multiple of ``F`` (starts, frame-major)."""
    parts, n = vr.shape[1:]
    b = blend(kflat, w, flat_idx).reshape(-1, parts, n)
    d = vr - s[:, None, None] * shift_by(b, e)
    den = np.sum(np.abs(vr) ** 2, axis=(-1, -2))  # slot 0 holds the relative means: shape too
    err = np.sum(np.abs(d) ** 2, axis=(-1, -2)) / np.where(den > 0, den, 1.0)
    mean_b = blend(s_keys[..., 0], w, np.zeros(parts, dtype=int)).mean(axis=1)
    t = np.repeat(v[..., 0].mean(axis=1), vr.shape[0] // v.shape[0]) - s * mean_b
    return err, t


def _one_hot_matches(v, s_keys, kflat, flat_idx, chosen, key, turn):
    """A frame that equals a key (up to a similarity) and was read in that key's basin is that
    key: one-hot weights in every band, whatever the other keys look like."""
    from .track import RIVAL

    w, s, m, t, err = chosen
    near = np.abs(np.angle(s * np.exp(-1j * np.nan_to_num(turn)))) <= RIVAL
    hit = np.nonzero((key >= 0) & near)[0]
    if hit.size == 0:
        return w, t, err
    w, t, err = w.copy(), t.copy(), err.copy()
    w[hit] = 0.0
    w[hit, :, key[hit]] = 1.0
    vr = v[hit].copy()
    vr[..., 0] -= v[hit, :, 0].mean(axis=1, keepdims=True)
    err[hit], t[hit] = _model_error(v[hit], vr, s_keys, kflat, flat_idx, w[hit], s[hit],
                                    shift_phasors(m[hit], v.shape[-1]))
    return w, t, err


#: Frames whose own best readings turn, from one to the next, more than this away from what the
#: neighbours' registration says, in more than :data:`MOSTLY` of the pairs, are independent poses
#: (not an animation, whose frames move little): they are tracked without that evidence.
JUMP = np.radians(30.0)
MOSTLY = 0.25


#: A frame's best reading is clear where every rival reading fits this much worse (``log``).
CLEAR = np.log(10.0)


def _independent_poses(err, s, near, track, key_turn) -> bool:
    """Whether the frames' clear readings disagree with their neighbours' turns too often: see
    :data:`JUMP` (a near-symmetric body's readings are seldom clear, and do not count)."""
    from .track import RIVAL

    unary = unary_costs(err, s, track, key_turn)
    rows = np.arange(unary.shape[0])
    best = np.argmin(unary, axis=1)
    chosen = s[rows, best]
    rival = np.abs(np.angle(s / chosen[:, None])) > RIVAL
    clear = np.min(np.where(rival, unary, np.inf), axis=1) - unary[rows, best] > CLEAR
    off = np.abs(np.angle(chosen[1:] / chosen[:-1] / near.scale)) > JUMP
    return bool(np.mean(off & clear[1:] & clear[:-1]) > MOSTLY)


def _complete_runs(v, s_keys, opts: WeightOptions, hyps, near, key_turn):
    """Every frame's hypotheses, with a fit in each reading its run suggests that it lacks
    (:func:`svgretarget.core.runs.missing_readings`): each key and start point turned to that
    reading, the best of them kept. ``hyps``: (err, s, w, m, t), shapes (F, H, ...); returned
    the same with more columns (``err`` inf where a frame has fewer)."""
    from .runs import missing_readings

    err, s, w, m, t = hyps
    f, h = err.shape
    want_f, want_rot = missing_readings(np.angle(s), unary_costs(err, s, opts.track, key_turn), near)
    if want_f.size == 0:
        return hyps
    turned = turned_similarity(v[want_f, 0], s_keys[:, 0], want_rot)
    extra = fit_weights(v[want_f], s_keys, turned, dataclasses.replace(opts, track=None, starts=None))
    order = np.argsort(want_f, kind="stable")
    want_f = want_f[order]
    slot = h + np.arange(want_f.size) - np.searchsorted(want_f, want_f)  # the n-th extra of its frame
    h2 = int(slot.max()) + 1

    def grow(a, fill, new):
        out = np.full((f, h2) + a.shape[2:], fill, dtype=a.dtype)
        out[:, :h] = a
        out[want_f, slot] = new[order]
        return out

    return (grow(err, np.inf, extra.error), grow(s, 1.0 + 0j, extra.scale[:, 0]), grow(w, 0.0, extra.weights),
            grow(m, 0.0, extra.part_shift), grow(t, 0j, extra.translation[:, 0]))
