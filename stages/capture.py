"""Capture stages: the rigid part (``fourier``, ``bbox``) and the weights (``nearest``,
``single``, ``multiscale``)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Literal

import numpy as np

from svgretarget.config import option
from svgretarget.core.fourier import contour, descriptors
from svgretarget.core.options import WeightOptions
from svgretarget.core.reparametrise import reparametrise_series
from svgretarget.core.retarget import model_contours
from svgretarget.core.similarity import bbox_similarity, fourier_similarity
from svgretarget.core.track import TrackOptions
from svgretarget.core.weights import fit_weights
from svgretarget.pipeline import Job, core_rows, drop_context, join_rows, take_rows


#: Frames are fitted in chunks of this many: temporaries stay small and in cache, and the
#: arithmetic of a frame does not depend on how many frames a job has (the same bytes out).
CHUNK = 128


def chunks(frames: np.ndarray):
    for i in range(0, frames.shape[0], CHUNK):
        yield frames[i:i + CHUNK]


def map_chunks(job: Job, fn, tasks: list, label: str) -> list:
    """``[fn(*t) for t in tasks]``, reporting progress chunk by chunk.

    Chunks have a fixed size, so a frame's arithmetic does not depend on the job's length or its
    batches: the same bytes out. (``--workers`` spreads whole batches of frames over processes;
    see :func:`svgretarget.pipeline.run_from`.)
    """
    total = job.frame_desc.shape[0]
    out = []
    for i, t in enumerate(tasks):
        out.append(fn(*t))
        job.tick(label, min((i + 1) * CHUNK, total), total)
    return out


@dataclass(frozen=True)
class FourierConfig:
    candidates: int = option(3, "rival start points kept per key; the joint weight fit starts from the best of them",
                             more="the best peaks over all shifts, and one more with the rotation held at 0", min=1)


def _similarity_chunk(frames, keys, candidates):
    return fourier_similarity(frames, keys, candidates, refine=1, upright=True)


class Fourier:
    """Least-squares similarity of each key onto each frame over all start points (no matching)."""

    name = "fourier"
    streams = True  # a map over frames: the runner may give it a batch at a time
    Config = FourierConfig
    requires = ("source_desc", "frame_desc")
    provides = ("similarity",)

    def __init__(self, config: FourierConfig):
        self.config = config

    def __call__(self, job: Job) -> Job:
        keys = job.source_desc[:, 0]
        tasks = [(chunk[:, 0], keys, self.config.candidates) for chunk in chunks(job.frame_desc)]
        return dataclasses.replace(job, similarity=join_rows(map_chunks(job, _similarity_chunk, tasks, self.name)))


@dataclass(frozen=True)
class BBoxConfig:
    pass


class BBox:
    """The paper's bounding-box similarity (eq. 7-9), in the principal-axis frame."""

    name = "bbox"
    streams = True  # a map over frames: the runner may give it a batch at a time
    Config = BBoxConfig
    requires = ("source_desc", "frame_desc")
    provides = ("similarity",)

    def __init__(self, config: BBoxConfig):
        self.config = config

    def __call__(self, job: Job) -> Job:
        return dataclasses.replace(job, similarity=bbox_similarity(job.frame_desc[:, 0], job.source_desc[:, 0]))


@dataclass(frozen=True)
class WeightsConfig:
    J: int | None = option(None, "at most J non-zero weights per band (default: all keys)", min=1)
    nonneg: bool = option(False, "require every weight >= 0 (no extrapolation past the keys)")
    joint: bool = option(True, "one similarity per frame fitted jointly with the weights; false: "
                               "the paper's per-key similarities")
    iterations: int = option(4, "alternations of weights and similarity (joint form)", min=0)
    starts: int = option(4, "joint form: each frame's rigid hypotheses, from this many best (key, start point) "
                            "candidates", more="20 deg apart or more; which one each frame keeps is chosen along "
                                               "the sequence (track)", min=1)
    reparametrise: int = option(0, "times the frame is resampled along the fitted blend and refitted "
                                   "(joint form)", min=0)
    respace: bool = option(True, "resample frames evenly along their own outline low-passed to cutoff, before "
                                 "the fit", more="so that noise on the outline (|frequency| > cutoff) "
                                                 "does not bend their spacing")
    cutoff: int | None = option(None, "the |frequency| that re-parametrisation and respacing low-pass to "
                                      "(default N/4)", more="they measure arc length on the frame low-passed to "
                                                            "|frequency| <= cutoff, so noise does not bend it", min=1)
    regularize: float = option(0.05, "pull of each band toward the coarser band's weights", min=0.0)
    growth: float = option(1.0, "the pull grows with frequency as (band's top |frequency|) ** growth",
                           more="fine bands, where registration and noise errors are largest, stay closer to "
                                "the coarse weights", min=0.0)
    shrink: float = option(200.0, "joint form: shrink each band's departure from the coarser band (0: off)",
                           more="a departure stays when it explains far more than noise would (noise "
                                "estimated per frame from the finest band)", min=0.0)
    track: bool = option(True, "the frames are a sequence: each frame's rigid basin chosen along it (false: "
                               "each on its own)",
                         more="the basin is the key, start point and rotation; chosen along the whole "
                              "sequence, a near-symmetric body does not flip; false: independent poses")
    smoothness: float = option(1.0, "weight of the motion's smoothness against each frame's own fit "
                                    "when tracking", min=0.0)
    extrapolate: float | None = option(0.25, "trust region: every weight >= -extrapolate (null: unbounded)",
                                       more="it keeps a wrong pose from being fitted by extrapolating far past the keys",
                                       min=0.0)
    bands: tuple[int, ...] | None = option(None, "upper |frequency| of each band (default 1,2,4,8,...,N/2)")
    solver: Literal["enumerate", "quadprog"] = option("enumerate", "exact vectorised enumeration of "
                                                                  "supports, or quadprog per problem")


@dataclass(frozen=True)
class NearestConfig:
    pass


def tracking_windows(job: Job, context: int):
    """``(window, core)`` slices for fitting a batch chunk by chunk: each chunk is the batch's
    own rows of one block of :data:`CHUNK` frames (numbered in the whole sequence), its window
    those rows and the rows of up to ``context`` frames either side, ``core`` the chunk's place
    in its window. Blocks and windows are fixed by frame numbers, so a frame is fitted in the
    same company however the job is batched: the same bytes out."""
    rows = job.frame_desc.shape[0]
    numbers = (np.asarray(job.frame_numbers) if len(job.frame_numbers) == rows
               else job.frame_offset + np.arange(1, rows + 1))
    own = core_rows(job)
    block = (numbers - 1) // CHUNK
    out = []
    start = own.start
    while start < own.stop:
        stop = start + int(np.searchsorted(block[start:own.stop], block[start], side="right"))
        first, last = block[start] * CHUNK + 1 - context, (block[start] + 1) * CHUNK + context
        lo, hi = int(np.searchsorted(numbers, first)), int(np.searchsorted(numbers, last, side="right"))
        out.append((slice(lo, hi), slice(start - lo, stop - lo)))
        start = stop
    return out


class _Weights:
    method = "multiscale"
    streams = True  # frames are fitted one chunk at a time, each on its own
    context = 16  # frames either side a chunk's tracking looks at (the runner brings them to a batch)
    requires = ("source_desc", "frame_desc", "similarity")
    provides = ("fit", "frame_desc")

    def __init__(self, config):
        self.config = config

    def options(self) -> WeightOptions:
        c = self.config
        return WeightOptions(method=self.method, max_keys=c.J, nonneg=c.nonneg, regularize=c.regularize,
                             joint=c.joint, iterations=c.iterations, solver=c.solver, band_edges=c.bands,
                             starts=c.starts, growth=c.growth, shrink=c.shrink,
                             lower=None if c.extrapolate is None else -c.extrapolate,
                             track=TrackOptions(smoothness=c.smoothness if c.track else 0.0))

    def __call__(self, job: Job) -> Job:
        tasks = [(job.source_desc, job.frame_desc[window], take_rows(job.similarity, window), core)
                 for window, core in tracking_windows(job, self.context)]
        results = map_chunks(job, self.fit_chunk, tasks, self.name)
        # the batch's own rows: the context frames were there for their neighbours' sake
        own = drop_context(job)
        return dataclasses.replace(own, fit=join_rows([r[0] for r in results]),
                                   frame_desc=np.concatenate([r[1] for r in results]))

    def fit_chunk(self, keys, frames, similarity, core=None):
        """The motion of the rows ``core`` of ``frames``; the others are context (their
        neighbours' sake in tracking)."""
        opts = self.options()
        if getattr(self.config, "respace", False):
            frames = np.stack([descriptors(reparametrise_series(frames[:, p], None, self.config.cutoff))
                               for p in range(frames.shape[1])], axis=1)
        fit = fit_weights(frames, keys, similarity, opts, core=core)
        if core is not None:
            frames = frames[core]
        rounds = getattr(self.config, "reparametrise", 0) if opts.joint else 0
        for _ in range(rounds):
            model = contour(model_contours(keys, fit))  # (F, P, N)
            frames = np.stack([descriptors(reparametrise_series(frames[:, p], model[:, p], self.config.cutoff))
                               for p in range(model.shape[1])], axis=1)
            fit = fit_weights(frames, keys, None, opts, start=fit)
        return fit, frames


class Multiscale(_Weights):
    """One weight vector per frequency band, coarse to fine (eq. 15)."""

    name = "multiscale"
    Config = WeightsConfig
    method = "multiscale"


class Single(_Weights):
    """One weight vector from all frequencies (eq. 14, as Bregler et al.)."""

    name = "single"
    Config = WeightsConfig
    method = "single"


class Nearest(_Weights):
    """The one key that fits the frame best under a similarity: the simplest baseline."""

    name = "nearest"
    Config = NearestConfig
    method = "nearest"
    context = 0  # each frame on its own

    def options(self) -> WeightOptions:
        return WeightOptions(method="nearest")


@dataclass(frozen=True)
class RetargetConfig:
    samples: int | None = option(None, "points per output contour (default: the sampling N)",
                                 more="more evaluates the same Fourier series more densely", min=8)


class Retarget:
    """Apply the captured similarity and band weights to the target keys (section 3.3)."""

    name = "retarget"
    streams = True  # a map over frames: the runner may give it a batch at a time
    Config = RetargetConfig
    requires = ("fit", "target_desc")
    provides = ("result", "result_desc")

    def __init__(self, config: RetargetConfig):
        self.config = config

    def __call__(self, job: Job) -> Job:
        from svgretarget.core.retarget import retarget

        n = job.fit.weights.shape[0]
        desc = np.concatenate([retarget(job.target_desc, take_rows(job.fit, slice(i, i + CHUNK)))
                               for i in range(0, n, CHUNK)])
        return dataclasses.replace(job, result=contour(desc, self.config.samples), result_desc=desc)
