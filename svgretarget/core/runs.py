"""Runs of aligned frames, and every reading of a run fitted in each of its frames.

Tracking (:mod:`svgretarget.core.track`) chooses one hypothesis per frame; where the frames
follow one another (their neighbours' registration aligns them), a path must turn as they turn,
so the reading of the character relative to the keys (its rotation basin) is one choice for the
whole run. That choice is only as good as the hypotheses: a near-symmetric body has as many
basins as symmetries, and a frame's own best starts can leave the right one out, so that no path
keeps to it. Here each frame of a run is also fitted in every basin its run's frames suggest: the
run's offsets ``rotation - turned so far`` (the neighbours' turns summed along the run),
clustered, and each carried to every frame by the turn summed to it.
"""

from __future__ import annotations

import numpy as np

from .track import RIVAL, Neighbours

#: Readings (offsets) a run tries at most, the best supported first.
READINGS = 4


def run_ids(near: Neighbours, frames: int) -> np.ndarray:
    """Which run each frame is in (runs end at cuts), shape (F,), numbered from 0."""
    ids = np.zeros(frames, dtype=int)
    if frames > 1:
        ids[1:] = np.cumsum(near.cut)
    return ids


def turned_so_far(near: Neighbours, frames: int) -> np.ndarray:
    """Each frame's rotation relative to its run's first frame (radians), shape (F,): the
    neighbours' turns summed along the run."""
    step = np.zeros(frames)
    if frames > 1:
        step[1:] = np.where(near.cut, 0.0, np.angle(near.scale))
    total = np.cumsum(step)
    ids = run_ids(near, frames)
    first = np.zeros(ids.max() + 1 if frames else 0, dtype=int)
    first[ids[::-1]] = np.arange(frames)[::-1]  # each run's first frame
    return total - total[first[ids]]


def readings(offsets: np.ndarray, support: np.ndarray, count: int = READINGS) -> np.ndarray:
    """Cluster centres of angles (radians): greedily, the best supported angle not within
    :data:`RIVAL` of a centre taken, at most ``count``.

    Parameters
    ----------
    offsets : ndarray, shape (M,)
    support : ndarray, shape (M,)
        Higher first; ties by order.

    Examples
    --------
    >>> np.degrees(readings(np.radians([0.0, 5.0, 90.0, -3.0]), np.array([3, 2, 1, 0]))).round(1).tolist()
    [0.0, 90.0]
    """
    order = np.argsort(-np.asarray(support, dtype=float), kind="stable")
    taken: list[float] = []
    for a in np.asarray(offsets)[order]:
        if len(taken) >= count:
            break
        if all(abs(np.angle(np.exp(1j * (a - c)))) > RIVAL for c in taken):
            taken.append(float(a))
    return np.array(taken)


def missing_readings(turn: np.ndarray, unary: np.ndarray, near: Neighbours) -> tuple[np.ndarray, np.ndarray]:
    """The (frame, rotation) fits that would give every frame each of its run's readings.

    Parameters
    ----------
    turn : ndarray, shape (F, H)
        Rotation of each hypothesis (radians).
    unary : ndarray, shape (F, H)
        Its cost alone (lower is better; ``inf``: none).
    near : Neighbours

    Returns
    -------
    frames : ndarray of int, shape (R,)
    rotation : ndarray, shape (R,)
        For each, a rotation no hypothesis of that frame is within :data:`RIVAL` of.
    """
    f, h = turn.shape
    ids = run_ids(near, f)
    phi = turned_so_far(near, f)
    offset = np.angle(np.exp(1j * (turn - phi[:, None])))
    # a frame's own ranking: its best hypothesis supports its reading most
    rank = np.argsort(np.argsort(unary, axis=1, kind="stable"), axis=1, kind="stable")
    out_f, out_r = [], []
    for run in range(ids.max() + 1 if f else 0):
        rows = np.nonzero(ids == run)[0]
        ok = np.isfinite(unary[rows])
        if rows.size < 2 or not ok.any():
            continue
        # support: how many frames rank a hypothesis of that offset first, then second, ...
        support = -rank[rows][ok].astype(float)
        centres = readings(offset[rows][ok], support)
        for c in centres:
            want = c + phi[rows]
            have = np.abs(np.angle(np.exp(1j * (turn[rows] - want[:, None])))) <= RIVAL
            lack = ~(have & np.isfinite(unary[rows])).any(axis=1)
            out_f.append(rows[lack])
            out_r.append(np.angle(np.exp(1j * want[lack])))
    if not out_f:
        return np.zeros(0, dtype=int), np.zeros(0)
    return np.concatenate(out_f), np.concatenate(out_r)
