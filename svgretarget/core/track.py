"""Tracking the rigid basin through a sequence: one hypothesis per frame, chosen for all frames at
once by dynamic programming (Viterbi).

A frame alone cannot always tell its rotation: a near-symmetric body turned by a fifth of a
circle, or an ellipse turned half way round, fits nearly as well, and with extrapolated weights
sometimes better. The frames of an animation move little from one to the next, so each frame
keeps several fitted hypotheses (key, start point, rotation basin) and the path through them that
best trades fit against motion is chosen:

    cost(path) = sum_f  unary(f, h_f)  +  sum_f  transition(h_f, h_f+1)

* ``unary`` is ``log(error + floor)``: a hypothesis twice as bad as another costs ``log 2`` more,
  whatever the frame's size or noise, plus a faint pull toward the keys' own orientation, which
  decides only where nothing else does (a round outline, whose rotation the fit cannot see).
* ``transition`` is a truncated quadratic in the change of rotation, log-scale and weights:
  smooth motion is cheap, and any jump costs at most ``cap``, so a sequence of independent poses
  is not forced to look smooth and a real cut in the motion costs a bounded amount.

Translation is left out of the transition on purpose. Measured from the origin, a similarity's
translation mixes in its rotation (``t = centroid - s * key centroid``), so turning a hypothesis
moves its translation by the keys' distance from the origin; measured at the character's
centroid, the only origin free of that, every hypothesis of a frame puts the character at the
same place, so translation cannot tell them apart.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: The error below which two hypotheses count as equally good (relative squared error).
FLOOR = 1e-6


@dataclass(frozen=True)
class TrackOptions:
    """Costs of the path through the hypotheses; see the module docstring.

    Attributes
    ----------
    rotation : float
        Rotation change per frame (radians) that costs 1/2.
    scale : float
        Change of log-scale per frame that costs 1/2.
    weights : float
        Change of the weight vector (Euclidean) per frame that costs 1/2.
    cap : float
        The most a transition can cost.
    upright : float
        Cost of a hypothesis turned half way round from the keys, relative to one not turned
        (``upright * (1 - cos(rotation)) / 2``); faint on purpose.
    smoothness : float
        Multiplies every transition cost (0: each frame on its own).
    """

    rotation: float = np.radians(15.0)
    scale: float = 0.1
    weights: float = 0.5
    cap: float = 4.0
    upright: float = 0.02
    smoothness: float = 1.0


def unary_costs(error: np.ndarray, scale: np.ndarray, opts: TrackOptions) -> np.ndarray:
    """Cost of each hypothesis alone, shape (F, H); ``inf`` where the fit failed.

    Parameters
    ----------
    error : ndarray, shape (F, H)
        Relative squared error of each hypothesis' fit.
    scale : complex ndarray, shape (F, H)
        Its complex scale (rotation ``arg``).
    """
    cost = np.log(np.maximum(error, 0.0) + FLOOR) + opts.upright * (1.0 - np.cos(np.angle(scale))) / 2
    return np.where(np.isfinite(cost), cost, np.inf)


def transition_costs(scale: np.ndarray, weights: np.ndarray, opts: TrackOptions) -> np.ndarray:
    """Cost of going from hypothesis ``i`` of frame ``f`` to ``j`` of frame ``f + 1``.

    Parameters
    ----------
    scale : complex ndarray, shape (F, H)
    weights : ndarray, shape (F, H, K)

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
    quad = np.where(np.isfinite(quad), quad, opts.cap)
    return opts.smoothness * np.minimum(quad, opts.cap)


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


def choose(error: np.ndarray, scale: np.ndarray, weights: np.ndarray, opts: TrackOptions | None) -> np.ndarray:
    """Each frame's hypothesis: along the sequence with ``opts`` (``smoothness`` 0: each frame
    on its own, ties broken toward the keys' orientation), else (``None``) the best fit of each.

    Shapes as in :func:`transition_costs`, ``error`` (F, H). Returns indices, shape (F,).
    """
    if opts is None:
        return np.argmin(np.where(np.isfinite(error), error, np.inf), axis=1)
    unary = unary_costs(error, scale, opts)
    if opts.smoothness <= 0 or error.shape[0] < 2:  # independent poses: the upright pull still breaks ties
        return np.argmin(unary, axis=1)
    return viterbi(unary, transition_costs(scale, weights, opts))
