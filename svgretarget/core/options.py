"""How the weights are fitted: the options of :func:`svgretarget.core.weights.fit_weights`, and
the trust region they imply."""

from __future__ import annotations

from dataclasses import dataclass

from .track import TrackOptions


@dataclass(frozen=True)
class WeightOptions:
    """How weights are fitted; see :mod:`svgretarget.core.weights` and :mod:`svgretarget.core.bands`."""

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
