"""Per-case accuracy metrics that do not let the mean hide the worst frames (issue 10, part 4).

    from bench.metrics import fitted_rotation, sequence_metrics
    m = sequence_metrics(scenario_error(job.result, truths), fitted_rotation(job), case.rotation)
    m.mean, m.p90, m.max, m.above_2x_median, m.flips
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

FLIP_DEGREES = 30.0


def wrap(angle):
    """Angles wrapped into (-pi, pi]."""
    return np.angle(np.exp(1j * np.asarray(angle, dtype=float)))


def fitted_rotation(job, mode: str = "first") -> np.ndarray:
    """The fitted rotation per frame (radians) of a job from ``svgretarget.api.capture_retarget``.

    ``mode="first"``: ``np.angle(job.fit.scale[:, 0])``, the first key's similarity (all keys
    share it in the joint form). ``mode="blend"``: the rotation the retarget applies to the
    coarse shape, ``angle(sum_k W[band of |w| = 1, k] * s_k)``; the same in the joint form, but in
    the paper's per-key form it is what the target turns by, while the first key's own similarity
    may be off by 180 degrees without harm when that key has little weight.
    """
    scale = np.asarray(job.fit.scale)
    if mode == "first":
        return np.angle(scale[:, 0])
    if mode != "blend":
        raise ValueError(f"mode must be 'first' or 'blend', not {mode!r}")
    w = np.asarray(job.fit.weights)[:, 0, :]  # band 0 holds |w| = 1
    return np.angle(np.sum(w * scale, axis=1))


def rotation_error(fitted, true) -> np.ndarray:
    """``|fitted - true|`` per frame, wrapped, in degrees."""
    return np.degrees(np.abs(wrap(np.asarray(fitted) - np.asarray(true))))


@dataclass(frozen=True)
class SequenceMetrics:
    """Errors in % of the true target's bounding-box diagonal; rotation errors in degrees."""

    frames: int
    mean: float
    p90: float
    max: float
    median: float
    above_2x_median: int  # frames with error > 2 * median
    flips: int  # frames whose fitted rotation is > flip_degrees from the truth
    worst: int  # index of the frame with the largest error
    worst_rotation_error: float  # degrees, at that frame
    max_rotation_error: float  # degrees, over all frames
    flip_frames: tuple = ()

    def row(self) -> list[str]:
        return [f"{self.mean:.3f}", f"{self.p90:.3f}", f"{self.max:.3f}", str(self.above_2x_median),
                str(self.flips), f"{self.worst} ({self.worst_rotation_error:.0f}°)"]


def sequence_metrics(errors, fitted_rot, true_rot, flip_degrees: float = FLIP_DEGREES) -> SequenceMetrics:
    """Metrics of one run on one sequence.

    Parameters
    ----------
    errors : array (F,)
        Per-frame error, % of the diagonal (``svgretarget.testing.scenario_error``).
    fitted_rot, true_rot : arrays (F,)
        Rotations in radians.
    """
    e = np.asarray(errors, dtype=float)
    rot = rotation_error(fitted_rot, true_rot)
    med = float(np.median(e))
    worst = int(np.argmax(e))
    flips = np.flatnonzero(rot > flip_degrees)
    return SequenceMetrics(len(e), float(e.mean()), float(np.percentile(e, 90)), float(e.max()), med,
                           int(np.sum(e > 2 * med)), len(flips), worst, float(rot[worst]), float(rot.max()),
                           tuple(int(i) for i in flips))


@dataclass(frozen=True)
class Summary:
    """Several cases' metrics together: means of the per-case mean and p90, the worst max, counts
    summed."""

    cases: int
    frames: int
    mean: float
    p90: float
    max: float
    above_2x_median: int
    flips: int
    cases_with_flips: int

    def row(self) -> list[str]:
        return [str(self.cases), f"{self.mean:.3f}", f"{self.p90:.3f}", f"{self.max:.3f}",
                str(self.above_2x_median), f"{self.flips} ({self.cases_with_flips} cases)"]


def summarize(items) -> Summary:
    items = list(items)
    if not items:
        return Summary(0, 0, float("nan"), float("nan"), float("nan"), 0, 0, 0)
    return Summary(len(items), sum(m.frames for m in items), float(np.mean([m.mean for m in items])),
                   float(np.mean([m.p90 for m in items])), max(m.max for m in items),
                   sum(m.above_2x_median for m in items), sum(m.flips for m in items),
                   sum(1 for m in items if m.flips))


def markdown(header, rows) -> str:
    lines = ["| " + " | ".join(header) + " |",
             "|" + "|".join("---" if i == 0 else "---:" for i in range(len(header))) + "|"]
    lines += ["| " + " | ".join(map(str, r)) + " |" for r in rows]
    return "\n".join(lines)
