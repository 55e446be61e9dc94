"""Tracking the rigid basin through a sequence: one hypothesis per frame, chosen for all frames at
once by dynamic programming (Viterbi).

A frame alone cannot always tell its rotation: a near-symmetric body turned by a fifth of a
circle, an ellipse turned half way round, or two keys that a quarter turn maps onto each other
fit alike. The frames of an animation say more about each other than about the keys: registered
onto its neighbour (:func:`~svgretarget.core.similarity.neighbour_similarity`), a frame tells how
much the character turned and grew since the one before, with none of that ambiguity. So each
frame keeps several fitted hypotheses (key, start point, rotation basin) and the path through
them that best agrees with both is chosen:

    cost(path) = sum_f  unary(f, h_f)  +  sum_f  transition(h_f, h_f+1)

* ``unary`` is ``log(error + floor)``: a hypothesis twice as bad as another costs ``log 2`` more,
  whatever the frame's size or noise; plus a pull toward the keys' own orientation, which decides
  between readings that fit alike; plus a price on any reading other than the key a frame equals
  (up to a similarity), where it equals one.
* ``transition`` between neighbours that one similarity aligns (not a cut): a quadratic in how
  far the hypotheses' change of rotation and log-scale departs from the neighbours' own, past a
  free margin of ``follow``, with no cap, in units of what that registration can tell
  (``sqrt(residual / rotational energy)``: a round outline tells little). Within a basin the
  frame's own fit chooses: the weights of consecutive frames can differ a lot where the keys
  look alike, so their change is no evidence here. A
  jump of a fifth of a circle inside a run of aligned frames is then far dearer than any better
  fit of a few frames buys: the orientation relative to the keys is one choice per run, made from
  all of its frames. At a cut (the neighbours far apart even when aligned), or with no neighbour
  registration, the change itself is priced and capped at ``cap``, so a real jump costs a
  bounded amount.

Translation is left out on purpose. Measured from the origin, a similarity's translation mixes
in its rotation (``t = centroid - s * key centroid``), so turning a hypothesis moves its
translation by the keys' distance from the origin; measured at the character's centroid, the only
origin free of that, every hypothesis of a frame puts the character at the same place, so
translation cannot tell them apart.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: The error below which two hypotheses count as equally good (relative squared error).
FLOOR = 1e-6


#: Two hypotheses of a frame whose rotations differ by more than this are rival readings.
RIVAL = np.radians(20.0)


@dataclass(frozen=True)
class TrackOptions:
    """Costs of the path through the hypotheses; see the module docstring.

    Attributes
    ----------
    rotation : float
        At a cut: rotation change per frame (radians) that costs 1/2.
    scale : float
        At a cut: change of log-scale per frame that costs 1/2.
    weights : float
        At a cut: change of the weight vector (Euclidean) per frame that costs 1/2.
    cap : float
        The most a transition at a cut can cost.
    upright : float
        Cost of a reading turned half way round from the keys, relative to one not turned
        (``upright * (1 - cos(rotation)) / 2``): it decides between readings that fit alike.
    smoothness : float
        Multiplies every transition cost (0: each frame on its own).
    follow : float
        Between aligned neighbours: departures from their own change of rotation (radians) and
        of log-scale up to this are free (hypotheses of one basin scatter that much); beyond it,
        each further ``spread`` costs 1/2, ``spread`` at least ``follow / 2``.
    cut : float
        Neighbours whose alignment leaves more relative squared error than this are a cut.
    key : float
        Cost of a reading other than the key a frame equals (up to a similarity).
    """

    rotation: float = np.radians(15.0)
    scale: float = 0.1
    weights: float = 0.5
    cap: float = 4.0
    upright: float = 0.02
    smoothness: float = 1.0
    follow: float = np.radians(10.0)
    cut: float = 0.25
    key: float = 2.0


@dataclass(frozen=True)
class Neighbours:
    """What consecutive frames say of each other (see
    :func:`~svgretarget.core.similarity.neighbour_similarity`).

    Attributes
    ----------
    scale : complex ndarray, shape (F - 1,)
        Frame ``f + 1`` is about ``scale[f]`` times frame ``f`` (turned and grown).
    spread : ndarray, shape (F - 1,)
        How far (radians; log-scale alike) that change can be trusted: ``sqrt(residual / G)``,
        ``G`` the smaller frame's rotational energy, the residual at least :data:`FLOOR`, the
        spread at least ``follow / 2``.
    cut : bool ndarray, shape (F - 1,)
    """

    scale: np.ndarray
    spread: np.ndarray
    cut: np.ndarray


def rotational_energy(desc: np.ndarray) -> np.ndarray:
    """How much a small turn changes an outline, not counting what a start shift undoes: per unit
    turn squared, relative to its energy, ``sum_w |a_w|^2 (1 - w)^2 / sum_w |a_w|^2`` over
    ``w != 0`` (a circle drawn once round, all in ``w = 1``, has none).

    Parameters
    ----------
    desc : complex ndarray, shape (F, N)

    Returns
    -------
    ndarray, shape (F,)
    """
    from .fourier import frequencies

    a = np.abs(np.asarray(desc)) ** 2
    a[:, 0] = 0
    w = frequencies(a.shape[-1])
    total = a.sum(axis=1)
    return (a * (1.0 - w) ** 2).sum(axis=1) / np.where(total > 0, total, 1.0)


def neighbours(desc: np.ndarray, opts: "TrackOptions") -> Neighbours:
    """The neighbours' registration of one outline per frame, desc (F, N)."""
    from .similarity import neighbour_similarity

    scale, residual = neighbour_similarity(desc)
    g = rotational_energy(desc)
    g = np.minimum(g[1:], g[:-1])
    with np.errstate(divide="ignore", invalid="ignore"):
        # the residual no less than the floor: where both are rounding (a circle), nothing is seen
        spread = np.sqrt(np.maximum(residual, FLOOR) / g)
    spread = np.maximum(np.where(np.isfinite(spread), spread, np.inf), opts.follow / 2)
    return Neighbours(scale, spread, ~(residual <= opts.cut) | ~np.isfinite(scale))


def unary_costs(error: np.ndarray, scale: np.ndarray, opts: TrackOptions, key_turn: np.ndarray | None = None) -> np.ndarray:
    """Cost of each hypothesis alone, shape (F, H); ``inf`` where the fit failed.

    Parameters
    ----------
    error : ndarray, shape (F, H)
        Relative squared error of each hypothesis' fit.
    scale : complex ndarray, shape (F, H)
        Its complex scale (rotation ``arg``).
    key_turn : ndarray, shape (F,), optional
        The rotation of the key each frame equals (NaN: none): readings more than :data:`RIVAL`
        from it cost ``opts.key`` more.
    """
    turn = np.angle(scale)
    cost = np.log(np.maximum(error, 0.0) + FLOOR) + opts.upright * (1.0 - np.cos(turn)) / 2
    if key_turn is not None:
        off = np.abs(np.angle(np.exp(1j * (turn - key_turn[:, None]))))
        cost = cost + np.where(off > RIVAL, opts.key, 0.0)  # NaN compares False: no price
    return np.where(np.isfinite(cost), cost, np.inf)


def transition_costs(scale: np.ndarray, weights: np.ndarray, opts: TrackOptions,
                     near: Neighbours | None = None) -> np.ndarray:
    """Cost of going from hypothesis ``i`` of frame ``f`` to ``j`` of frame ``f + 1``.

    Parameters
    ----------
    scale : complex ndarray, shape (F, H)
    weights : ndarray, shape (F, H, K)
    near : Neighbours, optional
        The frames' own registration onto each other; without it every pair counts as a cut.

    Returns
    -------
    ndarray, shape (F - 1, H, H)
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = scale[1:, None, :] / scale[:-1, :, None]  # (F-1, H_from, H_to)
        turn = np.angle(ratio) / opts.rotation
        grow = np.log(np.abs(ratio)) / opts.scale
    dw = np.linalg.norm(weights[1:, None, :, :] - weights[:-1, :, None, :], axis=-1) / opts.weights
    quad = 0.5 * (turn**2 + grow**2 + dw**2)
    quad = np.minimum(np.where(np.isfinite(quad), quad, opts.cap), opts.cap)
    if near is not None and near.scale.size:
        with np.errstate(divide="ignore", invalid="ignore"):
            rel = ratio / near.scale[:, None, None]
            spread = near.spread[:, None, None]
            off = np.maximum(np.abs(np.angle(rel)) - opts.follow, 0.0) / spread
            off_scale = np.maximum(np.abs(np.log(np.abs(rel))) - opts.follow, 0.0) / spread
            follow = 0.5 * (off**2 + off_scale**2)
        follow = np.where(np.isfinite(follow), follow, np.inf)
        quad = np.where(near.cut[:, None, None], quad, follow)
    return opts.smoothness * quad


def viterbi(unary: np.ndarray, transition: np.ndarray) -> np.ndarray:
    """The least-cost path through per-frame hypotheses.

    Parameters
    ----------
    unary : ndarray, shape (F, H)
    transition : ndarray, shape (F - 1, H, H)
        ``transition[f, i, j]``: from hypothesis ``i`` of frame ``f`` to ``j`` of frame ``f + 1``.
        Costs may be ``inf``, not NaN.

    Returns
    -------
    ndarray of int, shape (F,)
        The chosen hypothesis of each frame. Ties go to the lower index, so the answer does not
        depend on anything but the costs.

    Examples
    --------
    >>> u = np.array([[0.0, 0.1], [0.2, 0.0], [0.0, 0.1]])
    >>> t = np.array([[[0.0, 1.0], [1.0, 0.0]]] * 2)
    >>> viterbi(u, t).tolist()
    [0, 0, 0]
    """
    f, h = unary.shape
    path = np.empty(f, dtype=np.int64)
    if f == 0:
        return path
    # H is a handful: plain floats in lists take half the time of a few numpy calls per frame,
    # with the same sums (one addition each) and ties to the lower index (strict <, as argmin)
    un, tr, hs = unary.tolist(), transition.tolist(), range(h)
    acc, back = un[0], []
    for i in range(f - 1):
        ti, best, arg = tr[i], [], []
        for j in hs:
            b, q = acc[0] + ti[0][j], 0
            for r in range(1, h):
                v = acc[r] + ti[r][j]
                if v < b:
                    b, q = v, r
            best.append(b)
            arg.append(q)
        nxt = un[i + 1]
        acc = [best[j] + nxt[j] for j in hs]
        back.append(arg)
    j = min(hs, key=acc.__getitem__)  # the first least
    path[-1] = j
    for i in range(f - 2, -1, -1):
        j = back[i][j]
        path[i] = j
    return path


def margins(unary: np.ndarray, transition: np.ndarray, path: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """How far each frame's chosen reading is ahead of its best rival: the least cost of a whole
    path through a hypothesis turned more than :data:`RIVAL` from the chosen one at that frame,
    less the chosen path's cost (min-marginals, forward and backward). ``inf`` where no rival
    reading was fitted; in the units of the costs (``log`` of an error ratio).

    Shapes as in :func:`viterbi`; ``path`` (F,), ``scale`` (F, H). Returns (F,).
    """
    f, h = unary.shape
    if f == 0:
        return np.zeros(0)
    fwd = np.empty((f, h))
    bwd = np.zeros((f, h))
    fwd[0] = unary[0]
    with np.errstate(invalid="ignore"):
        for i in range(1, f):
            fwd[i] = np.min(fwd[i - 1][:, None] + transition[i - 1], axis=0) + unary[i]
        for i in range(f - 2, -1, -1):
            bwd[i] = np.min(transition[i] + (unary[i + 1] + bwd[i + 1])[None, :], axis=1)
    total = fwd + bwd
    rows = np.arange(f)
    chosen = total[rows, path]
    turn = np.angle(scale / scale[rows, path][:, None])
    rival = np.abs(turn) > RIVAL
    best_rival = np.min(np.where(rival & np.isfinite(total), total, np.inf), axis=1)
    with np.errstate(invalid="ignore"):
        out = best_rival - chosen
    return np.where(np.isfinite(out), out, np.inf)


def choose(error: np.ndarray, scale: np.ndarray, weights: np.ndarray, opts: TrackOptions | None,
           near: Neighbours | None = None, key_turn: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Each frame's hypothesis: along the sequence with ``opts`` (``smoothness`` 0: each frame
    on its own, ties broken toward the keys' orientation), else (``None``) the best fit of each.

    Shapes as in :func:`transition_costs`, ``error`` (F, H); ``near`` and ``key_turn`` as there
    and in :func:`unary_costs`.

    Returns
    -------
    pick : ndarray of int, shape (F,)
    margin : ndarray, shape (F,)
        See :func:`margins` (each frame alone where the frames are not tracked).
    """
    if opts is None:
        pick = np.argmin(np.where(np.isfinite(error), error, np.inf), axis=1)
        return pick, _frame_margins(unary_costs(error, scale, TrackOptions(upright=0.0, key=0.0)), pick, scale)
    unary = unary_costs(error, scale, opts, key_turn)
    if opts.smoothness <= 0 or error.shape[0] < 2:  # independent poses: the upright pull still breaks ties
        pick = np.argmin(unary, axis=1)
        return pick, _frame_margins(unary, pick, scale)
    trans = transition_costs(scale, weights, opts, near)
    pick = viterbi(unary, trans)
    return pick, margins(unary, trans, pick, scale)


def _frame_margins(unary: np.ndarray, pick: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """:func:`margins` of frames chosen each on its own (no transitions): a frame's best rival
    reading's cost less its chosen one's."""
    rows = np.arange(unary.shape[0])
    rival = np.abs(np.angle(scale / scale[rows, pick][:, None])) > RIVAL
    with np.errstate(invalid="ignore"):
        out = np.min(np.where(rival, unary, np.inf), axis=1) - unary[rows, pick]
    return np.where(np.isfinite(out), out, np.inf)


#: A frame whose chosen reading is ahead of its best rival by less than this (``log`` of an error
#: ratio over the whole path, see :func:`margins`) is worth an artist's look.
CHECK = 0.5


def frames_to_check(margin: np.ndarray, error: np.ndarray, check: float = CHECK,
                    poor: float = 10.0) -> list[tuple[int, int, str]]:
    """Runs of frames an artist should look at, numbered from 1: where two readings (rotation
    basins) fit alike, and where the fit is far worse than the sequence's median.

    Parameters
    ----------
    margin, error : ndarray, shape (F,)
        As in :class:`~svgretarget.core.weights.Fit`.
    check : float
        Margins below this count as alike.
    poor : float
        Errors above ``poor`` times the median (and above 1e-3) count as poor fits.

    Returns
    -------
    list of (first, last, reason)

    Examples
    --------
    >>> frames_to_check(np.array([5.0, 0.1, 0.2, 5.0, np.inf]), np.zeros(5))
    [(2, 3, 'two orientations fit alike')]
    """
    margin = np.asarray(margin, dtype=float)
    error = np.asarray(error, dtype=float)
    flags = []
    if margin.size:
        flags.append((margin < check, "two orientations fit alike"))
    if error.size:
        flags.append((error > max(poor * float(np.median(error)), 1e-3), "the fit is poor"))
    out = []
    for mask, reason in flags:
        edges = np.diff(np.concatenate([[0], mask.astype(int), [0]]))
        for a, b in zip(np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0]):
            out.append((int(a) + 1, int(b), reason))
    return sorted(out)
