"""Cutting a job into batches of frames (or rows) and joining the batches' rows again."""

from __future__ import annotations

import dataclasses

from .job import Job

#: Job fields with a row per kept frame (``frames`` holds every frame drawn, skipped ones too).
ROW_FIELDS = ("frame_samples", "frame_desc", "similarity", "fit", "result", "result_desc", "frame_numbers",
              "frame_labels")

#: What a writing stage's final call still gets of the frames: the motion, and which frames.
KEPT_FOR_SINK = ("fit", "frame_numbers", "frame_labels")


def rows_in(job: Job) -> int:
    """Frames (rows) in the job's per-frame arrays, 0 if it has none yet."""
    for name in ("frame_samples", "frame_desc", "similarity", "fit", "result", "result_desc"):
        v = getattr(job, name)
        if v is not None:
            return (v.weights if name == "fit" else getattr(v, "scale", v)).shape[0]
    return 0


def take_rows(value, rows: slice):
    """Rows of a per-frame value: an array, a tuple, or a dataclass of arrays (SimilarityFit, Fit)."""
    if value is None:
        return None
    if dataclasses.is_dataclass(value):
        out = {}
        for f in dataclasses.fields(value):
            v = getattr(value, f.name)
            out[f.name] = v[rows] if hasattr(v, "ndim") and v.ndim >= 1 and v.shape[0] > 0 else v
        return type(value)(**out)
    return value[rows]


def join_rows(values: list):
    """Per-frame values of several batches joined along frames (see :func:`take_rows`)."""
    import numpy as np

    first = values[0]
    if first is None:
        return None
    if isinstance(first, tuple):
        return sum(values, ())
    if dataclasses.is_dataclass(first):
        out = {}
        for f in dataclasses.fields(first):
            v = getattr(first, f.name)
            out[f.name] = (np.concatenate([getattr(x, f.name) for x in values])
                           if hasattr(v, "ndim") and v.ndim >= 1 else v)
        return type(first)(**out)
    return np.concatenate(values)


def frame_batches(job: Job, by_frames: bool, size: int, context: int = 0):
    """Sub-jobs of ``size`` frames (or rows) each, with ``frame_offset`` set; by frames, each
    also holds up to ``context`` frames of the batches before and after it (``Job.context``
    says how many), read once: the frames stream through a window."""
    if not by_frames:
        yield from row_batches(job, size)
        return
    import itertools

    context = min(context, size)
    frames = iter(job.frames)
    total = len(job.frames)
    before: list = []
    ahead = list(itertools.islice(frames, size + context))  # this batch's frames and those after
    start = 0
    while True:
        core, after = ahead[:size], ahead[size:size + context]
        yield dataclasses.replace(job, frames=tuple(before + core + after), frame_offset=start - len(before),
                                  context=(len(before), len(after)), skipped=(), log=())
        if start + size >= total:
            return
        before = (before + core)[len(before) + len(core) - context:] if context else []
        ahead = after + list(itertools.islice(frames, size))
        start += size


def core_rows(job: Job) -> slice:
    """The rows of a batch's own frames, past the context frames around them (see
    :func:`frame_batches`): rows are in frame order, and ``frame_numbers`` says whose they are."""
    before, after = job.context
    rows = rows_in(job)
    if not before and not after:
        return slice(0, rows)
    numbers = job.frame_numbers if len(job.frame_numbers) == rows else range(job.frame_offset + 1,
                                                                             job.frame_offset + rows + 1)
    first, last = job.frame_offset + before + 1, job.frame_offset + len(job.frames) - after
    lo = sum(1 for n in numbers if n < first)
    return slice(lo, lo + sum(1 for n in numbers if first <= n <= last))


def drop_context(job: Job) -> Job:
    """The batch without its context frames: its own frames and their rows only."""
    before, after = job.context
    if not before and not after:
        return job
    rows = core_rows(job)
    return dataclasses.replace(job, **{n: take_rows(getattr(job, n), rows) for n in ROW_FIELDS},
                               frames=tuple(job.frames[before:len(job.frames) - after]),
                               frame_offset=job.frame_offset + before, context=(0, 0))


def row_batches(job: Job, size: int):
    """Sub-jobs of ``size`` rows each of the job's per-frame arrays, with ``frame_offset`` set."""
    for start in range(0, rows_in(job), size):
        rows = slice(start, start + size)
        yield dataclasses.replace(job, **{n: take_rows(getattr(job, n), rows) for n in ROW_FIELDS},
                                  frame_offset=start, skipped=(), log=())
