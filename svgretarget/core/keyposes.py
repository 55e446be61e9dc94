"""Key poses suggested: the K frames of a sequence that best explain all the others under the
capture's own model (a similarity per frame and key-shape weights on Fourier descriptors).

Two selectors:

* :func:`greedy_keys`: forward selection on the fit residual. Start from the frame that fits all
  others best under a similarity alone, then repeatedly add the frame whose joining the keys most
  lowers the mean fit error of all frames (the fit is :func:`svgretarget.core.weights.fit_weights`
  itself, ``single`` weights on a coarse copy, so the search sees the model the capture uses).
* :func:`kmedoids_keys`: k-medoids (build, then swaps) on the similarity-normalised distance
  between frames: the residual of the best similarity (rotation, scale, translation and start
  point) of one frame onto the other.

Measured on sequences built from known keys (``bench/keys.py``), greedy selection reproduces the
frames about as well as the true keys, k-medoids does not: medoids sit in the middle of the
sequence's clusters, while a blend model needs the extremes (the keys are the corners of the
blends' simplex). Greedy is the default.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .options import WeightOptions
from .register import align_similarity, apply_similarity, register_keys
from .fourier import shift
from .similarity import fourier_similarity
from .weights import fit_weights

#: The fit the greedy search scores candidates with: one weight vector (eq. 14), each frame on
#: its own (no tracking), few alternations and starts; fast and close to the capture's ranking.
SEARCH_FIT = WeightOptions(method="single", iterations=2, starts=2, track=None)

#: The fit the error table reports: the capture's default (multiscale) weights on every frame.
REPORT_FIT = WeightOptions()


def key_descriptors(desc: np.ndarray, keys, align: bool = True) -> np.ndarray:
    """The frames ``keys`` of ``desc`` (F, P, N) as registered key descriptors (K, P, N).

    With ``align``, each key (all its parts) is first moved by the similarity that maps its main
    outline onto the first key's (:func:`~svgretarget.core.register.align_similarity`), as the
    ``sample`` stage does with ``source.keys: {frames: [...]}``: frames of a clip seen in one
    orientation and size, like drawn key poses. Then each part's keys are shifted onto the first
    key's start point, as the ``register`` stage does.
    """
    k = np.array(desc[list(keys)], dtype=complex)
    if align:
        k = apply_similarity(k, *align_similarity(k[:, 0]))
    for p in range(k.shape[1]):
        k[:, p], _ = register_keys(k[:, p], 0, 0.0)
    return k


def fit_errors(desc: np.ndarray, keys, opts: WeightOptions = SEARCH_FIT) -> np.ndarray:
    """Each frame's relative squared descriptor error when the frames ``keys`` are the keys.

    Parameters
    ----------
    desc : complex ndarray, shape (F, P, N)
        Frame descriptors, part 0 the main (largest) outline.
    keys : sequence of int
        Frame indices.

    Returns
    -------
    ndarray, shape (F,)
        ``Fit.error``: ``||V - model||^2 / ||V||^2`` per frame.
    """
    # aligned to the earliest key, as the key-pose file and the job align them
    k = key_descriptors(desc, sorted(keys))
    sim = fourier_similarity(desc[:, 0], k[:, 0], 2, refine=1, upright=True)
    return fit_weights(desc, k, sim, opts).error


def pose_distances(desc: np.ndarray, rows: int = 64) -> np.ndarray:
    """Similarity-normalised distance between every two frames (main outline): the relative
    residual of the best similarity of frame ``j`` onto frame ``i`` over all start points,
    symmetrised. Shape (F, F), zero on the diagonal."""
    v = desc[:, 0]
    f = v.shape[0]
    d = np.empty((f, f))
    for i in range(0, f, rows):
        d[i:i + rows] = fourier_similarity(v[i:i + rows], v, 1, refine=1).residual
    d = 0.5 * (d + d.T)
    np.fill_diagonal(d, 0.0)
    return np.clip(d, 0.0, None)


@dataclass(frozen=True)
class Selection:
    """Keys chosen for 1..len(order) keys.

    ``sets[k - 1]`` holds the frame indices (0-based, in sequence order) chosen for ``k`` keys;
    for greedy selection each set is the one before plus one frame.
    """

    method: str
    sets: tuple

    def keys(self, k: int) -> tuple:
        return self.sets[k - 1]


def _candidates(err: np.ndarray, chosen: list, limit: int | None) -> np.ndarray:
    """Frames to try as the next key: all, or ``limit`` of them: half the worst-fitted frames
    (a missing key is a frame the current keys explain worst), half spread evenly."""
    f = err.shape[0]
    free = np.setdiff1d(np.arange(f), chosen)
    if limit is None or free.size <= limit:
        return free
    worst = free[np.argsort(-err[free], kind="stable")[: limit // 2]]
    even = free[np.linspace(0, free.size - 1, limit - worst.size).round().astype(int)]
    return np.unique(np.concatenate([worst, even]))


def _mean_error(desc, keys, opts):
    """The search's score of a key set: the mean relative squared error of all frames (measured
    better than the mean of its square root, the RMS the table reports: bench/keys.py), and the
    frames' errors."""
    e = fit_errors(desc, list(keys), opts)
    return float(e.mean()), e


def exchange(desc: np.ndarray, keys, opts: WeightOptions = SEARCH_FIT, candidates: int | None = 48,
             passes: int = 2) -> tuple:
    """Improve a key set by exchanges on the same criterion: each key in turn is replaced by the
    candidate frame that lowers the mean fit error most, if any does; ``passes`` rounds at most.

    Forward selection is myopic: its first key is the frame that fits all the others best under
    a similarity alone, a middle pose, which a blend model would rather have at an extreme.
    """
    keys = list(keys)
    score, err = _mean_error(desc, keys, opts)
    for _ in range(passes):
        improved = False
        for i in range(len(keys)):
            rest = keys[:i] + keys[i + 1:]
            for c in _candidates(err, keys, candidates):
                trial = rest + [int(c)]
                s, e = _mean_error(desc, trial, opts)
                if s < score * (1 - 1e-9):
                    score, err, keys, improved = s, e, trial, True
        if not improved:
            break
    return tuple(sorted(keys))


def greedy_keys(desc: np.ndarray, k: int, opts: WeightOptions = SEARCH_FIT, candidates: int | None = 48,
                distances: np.ndarray | None = None, refine: int = 2, counts=None) -> Selection:
    """Forward selection of ``k`` keys on the mean fit error of all frames, then exchanges.

    Parameters
    ----------
    desc : complex ndarray, shape (F, P, N)
    k : int
        Keys to choose (at most F).
    opts : WeightOptions
        The fit each candidate set is scored with.
    candidates : int, optional
        Frames tried per step (the worst-fitted half and an even spread); ``None``: every frame.
    distances : ndarray (F, F), optional
        :func:`pose_distances`, if already computed (it picks the first key).
    refine : int
        Rounds of :func:`exchange` on each set (0: forward selection alone, nested sets).
    counts : iterable of int, optional
        The key counts whose sets are refined (default all); the others are forward selection's.

    Returns
    -------
    Selection
    """
    f = desc.shape[0]
    k = min(k, f)
    dist = pose_distances(desc) if distances is None else distances
    chosen = [int(np.argmin(dist.mean(axis=0)))]  # one key: a similarity alone
    err = dist[:, chosen[0]]
    sets = [tuple(chosen)]
    while len(chosen) < k:
        best = None
        for c in _candidates(err, chosen, candidates):
            score, e = _mean_error(desc, chosen + [int(c)], opts)
            if best is None or score < best[0]:
                best = (score, int(c), e)
        chosen.append(best[1])
        err = best[2]
        sets.append(tuple(sorted(chosen)))
    todo = set(range(1, k + 1) if counts is None else counts)
    if refine:
        # exchanges from the forward set and from the blend simplex's corners: one swap at a
        # time stops at a local best, and the two starts rarely share it
        corners = extreme_keys(desc, k, dist).sets
        out = []
        for s in sets:
            if len(s) in todo and len(s) > 1:
                tries = {exchange(desc, s, opts, candidates, refine),
                         exchange(desc, corners[len(s) - 1], opts, candidates, refine)}
                s = min(sorted(tries), key=lambda t: _mean_error(desc, t, opts)[0])
            out.append(s)
        sets = out
    return Selection("greedy", tuple(sets))


def kmedoids(dist: np.ndarray, k: int, max_swaps: int = 200) -> list[int]:
    """k-medoids on a distance matrix: greedy build, then the best improving swap until none
    (PAM). Returns the medoids' indices, sorted."""
    f = dist.shape[0]
    k = min(k, f)
    medoids = [int(np.argmin(dist.sum(axis=0)))]
    near = dist[:, medoids[0]].copy()
    while len(medoids) < k:
        gain = np.maximum(near[:, None] - dist, 0.0).sum(axis=0)
        gain[medoids] = -1.0
        m = int(np.argmax(gain))
        medoids.append(m)
        near = np.minimum(near, dist[:, m])
    for _ in range(max_swaps):
        cost = np.min(dist[:, medoids], axis=1).sum()
        best = (cost, None, None)
        for i in range(k):
            rest = [m for j, m in enumerate(medoids) if j != i]
            others = np.min(dist[:, rest], axis=1) if rest else np.full(f, np.inf)
            trial = np.minimum(others[:, None], dist).sum(axis=0)  # swap medoid i for each frame
            trial[medoids] = np.inf
            o = int(np.argmin(trial))
            if trial[o] < best[0] - 1e-12 * max(cost, 1.0):
                best = (trial[o], i, o)
        if best[1] is None:
            break
        medoids[best[1]] = best[2]
    return sorted(medoids)


def kmedoids_keys(desc: np.ndarray, k: int, distances: np.ndarray | None = None, upto: int | None = None) -> Selection:
    """k-medoids keys for 1..``upto`` (default ``k``) keys, each count on its own."""
    dist = pose_distances(desc) if distances is None else distances
    top = min(max(k, upto or k), desc.shape[0])
    return Selection("kmedoids", tuple(tuple(kmedoids(dist, j)) for j in range(1, top + 1)))


def normalised(desc: np.ndarray, distances: np.ndarray | None = None) -> np.ndarray:
    """Each frame's main outline moved onto the most central frame's pose (similarity and start
    point undone), centred: shape (F, N)."""
    v = desc[:, 0]
    dist = pose_distances(desc) if distances is None else distances
    ref = int(np.argmin(dist.mean(axis=0)))
    sim = fourier_similarity(v, v[ref][None], 1, refine=2)
    s, t, m = sim.scale[:, 0], sim.translation[:, 0], sim.shift[:, 0]
    w = v.copy()
    w[:, 0] -= t
    # V ~ s * shift(R, m) + t: so shift((V - t) / s, -m) is the frame in R's pose
    w = shift(w / s[:, None], -m)
    w[:, 0] = 0
    return w


def extreme_keys(desc: np.ndarray, k: int, distances: np.ndarray | None = None, upto: int | None = None) -> Selection:
    """The corners of the frames' blend simplex, by successive projection (SPA) on the
    normalised descriptors: the frame farthest from the mean, then each time the frame farthest
    from the affine span of those chosen. Frames that are blends of K keys have the keys as
    corners, so this recovers key frames; nested sets for 1..``upto`` keys."""
    x = normalised(desc, distances)
    x = np.concatenate([x.real, x.imag], axis=1)
    x = x - x.mean(axis=0)
    top = min(max(k, upto or k), desc.shape[0])
    chosen = [int(np.argmax((x ** 2).sum(axis=1)))]
    r = x - x[chosen[0]]
    while len(chosen) < top:
        n = (r ** 2).sum(axis=1)
        n[chosen] = -1.0
        c = int(np.argmax(n))
        chosen.append(c)
        u = r[c] / max(np.linalg.norm(r[c]), 1e-300)
        r = r - np.outer(r @ u, u)
    return Selection("extremes", tuple(tuple(sorted(chosen[:j])) for j in range(1, top + 1)))


@dataclass(frozen=True)
class ErrorRow:
    """The expected fit error with ``keys`` keys, as RMS relative descriptor error in percent
    (``100 * sqrt(Fit.error)``: the model's misfit as a share of the outline's size)."""

    count: int
    frames: tuple
    mean: float
    p90: float
    max: float


def model_errors(desc: np.ndarray, key_desc: np.ndarray, opts: WeightOptions = REPORT_FIT) -> np.ndarray:
    """Each frame's RMS relative descriptor error in percent, ``100 * sqrt(Fit.error)``, with the
    registered keys ``key_desc`` (K, P, N) under ``opts`` (default: the capture's fit)."""
    sim = fourier_similarity(desc[:, 0], key_desc[:, 0], 3, refine=1, upright=True)
    return 100.0 * np.sqrt(np.clip(fit_weights(desc, key_desc, sim, opts).error, 0.0, None))


def error_row(desc: np.ndarray, keys, opts: WeightOptions = REPORT_FIT) -> ErrorRow:
    """:class:`ErrorRow` of the frames ``keys`` as keys (aligned to the first), under ``opts``
    (default: the capture's fit)."""
    rms = model_errors(desc, key_descriptors(desc, keys), opts)
    return ErrorRow(len(keys), tuple(int(i) for i in keys), float(rms.mean()), float(np.percentile(rms, 90)),
                    float(rms.max()))


def select(desc: np.ndarray, k: int, method: str = "greedy", upto: int | None = None,
           candidates: int | None = 48, counts=None, opts: WeightOptions = SEARCH_FIT, refine: int = 2) -> Selection:
    """Keys for 1..``upto`` (default ``k``) keys by ``method`` (``"greedy"`` or ``"kmedoids"``);
    greedy refines the sets of ``counts`` (default: ``k`` alone)."""
    upto = max(k, upto or k)
    dist = pose_distances(desc)
    if method == "greedy":
        return greedy_keys(desc, upto, opts, candidates, dist, refine, (k,) if counts is None else counts)
    if method == "kmedoids":
        return kmedoids_keys(desc, k, dist, upto)
    if method == "extremes":
        return extreme_keys(desc, k, dist, upto)
    raise ValueError(f"unknown key selection method {method!r}: greedy, kmedoids or extremes")
