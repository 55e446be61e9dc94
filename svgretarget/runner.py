"""Running a job's pipeline: stage by stage, streaming the stages that are maps over frames in
batches, into a writing stage that takes them batch by batch."""

from __future__ import annotations

import dataclasses
import time
from typing import Callable

from .batches import KEPT_FOR_SINK, ROW_FIELDS, join_rows, rows_in
from .errors import NoUsableFrames
from .job import Job
from .parallel import call_stage, processed
from .registry import StageRegistry


def run(spec, registry: StageRegistry | None = None, progress: Callable | None = None) -> Job:
    """Run a validated job's pipeline and return the final :class:`Job`."""
    return run_from(Job(spec=spec, progress=progress), registry)


#: Frames per batch when the runner streams: a multiple of the capture stages' chunk (128), so a
#: frame is fitted in the same company as in one whole pass, and the bytes are the same.
BATCH = 256


def streams(cls) -> bool:
    """A stage that is a map over frames: run on a batch of frames it gives those frames' rows."""
    return bool(getattr(cls, "streams", False))


def is_sink(cls) -> bool:
    """A writing stage that takes the frames batch by batch: ``begin(job)``, ``add(state, batch)``
    for each batch, ``finish(state, job) -> Job``."""
    return all(callable(getattr(cls, m, None)) for m in ("begin", "add", "finish"))


def _logged(log: tuple, name: str, seconds: float) -> tuple:
    """Add seconds to a stage's entry (batches of one stage add up), in first-run order."""
    names = [n for n, _ in log]
    if name in names:
        i = names.index(name)
        return log[:i] + ((name, log[i][1] + seconds),) + log[i + 1:]
    return log + ((name, seconds),)


def run_from(job: Job, registry: StageRegistry | None = None, batch: int | None = None,
             keep: tuple[str, ...] | None = None) -> Job:
    """Run ``job.spec.pipeline`` on a job whose earlier fields may already be filled.

    Consecutive stages that are maps over frames (``streams = True``) run on batches of
    ``batch`` frames (default :data:`BATCH`; ``0`` runs every stage on the whole job), and a
    writing stage after them that takes batches (see :func:`is_sink`) gets each batch as it is
    done: the frames are never all in memory at once. Otherwise the batches' rows are joined
    again for the next stage. Either way the bytes out are the same.

    ``keep`` names the per-frame fields (:data:`ROW_FIELDS`) the caller wants in the result;
    with it, the others are let go batch by batch unless a later stage needs them (default:
    all are kept).
    """
    registry = registry or StageRegistry.installed()
    batch = BATCH if batch is None else batch
    steps = [(step, registry.get(step.use)) for step in job.spec.pipeline]
    i = 0
    while i < len(steps):
        j = i
        while batch and j < len(steps) and streams(steps[j][1]):
            j += 1
        if j > i and _splittable(job, steps[i][1]):
            sink = steps[j] if j < len(steps) and is_sink(steps[j][1]) else None
            wanted = None if keep is None else set(keep).union(*(cls.requires for _, cls in steps[j:]))
            job = _stream(job, steps[i:j], sink, batch, wanted)
            i = j + (sink is not None)
            continue
        step, cls = steps[i]
        t0 = time.perf_counter()
        out = call_stage(step, cls, cls(step.config), job)
        job = dataclasses.replace(out, log=_logged(out.log, cls.name, time.perf_counter() - t0))
        i += 1
    return job


def _splittable(job: Job, first) -> bool:
    return ("frames" in first.requires and len(job.frames) > 0) or rows_in(job) > 0


def _stream(job: Job, run: list, sink, size: int, wanted: set | None = None) -> Job:
    """Run stages that stream on batches; feed a sink, or join the batches' rows (those
    ``wanted``, or all)."""
    by_frames = "frames" in run[0][1].requires and len(job.frames) > 0
    total = len(job.frames) if by_frames else rows_in(job)
    progress = job.progress
    provided = {n for _, cls in run for n in cls.provides}
    if sink is not None:  # what the sink and the final job need; the rest of a batch is let go
        provided = (provided - set(ROW_FIELDS)) | (set(sink[1].requires) & provided) | set(KEPT_FOR_SINK)
    elif wanted is not None:
        provided = (provided - set(ROW_FIELDS)) | (wanted & provided)
    state = None
    kept: list[dict] = []  # each batch's rows
    log, skipped, last = job.log, job.skipped, None
    context = max((int(getattr(cls, "context", 0)) for _, cls in run), default=0) if by_frames else 0
    for part, batch_log, batch_skipped in processed(job, run, by_frames, size, provided, total, context, sink):
        for n, t in batch_log:
            log = _logged(log, n, t)
        skipped += batch_skipped
        if part is None:  # a batch of bad frames only: the others may still do
            continue
        if sink is not None:
            step, cls = sink
            t0 = time.perf_counter()
            if state is None:
                writer = cls(step.config)
                state = writer.begin(part)
            writer.add(state, part)
            log = _logged(log, cls.name, time.perf_counter() - t0)
            part = dataclasses.replace(part, **{n: getattr(part, n) if n in KEPT_FOR_SINK else None
                                                for n in ROW_FIELDS}, prepared=None)
        kept.append({n: getattr(part, n) for n in ROW_FIELDS})
        last = part
    if last is None:
        raise NoUsableFrames(f"{job.spec.source.frames}: no usable frames", skipped)
    rows = {n: join_rows([k[n] for k in kept]) for n in ROW_FIELDS}
    del kept  # the batches' rows are joined: let them go before the writer's last pass
    joined = dataclasses.replace(last, **rows, frames=job.frames, frame_offset=0, skipped=skipped, log=log,
                                 progress=progress)
    if sink is None:
        return joined
    step, cls = sink
    t0 = time.perf_counter()
    out = writer.finish(state, joined)
    return dataclasses.replace(out, log=_logged(out.log, cls.name, time.perf_counter() - t0))
