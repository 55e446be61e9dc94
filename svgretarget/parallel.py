"""Running the stages that stream on batches: in this process, or in worker processes while
this one reads the next batches."""

from __future__ import annotations

import dataclasses
import time

from .batches import drop_context, frame_batches, rows_in
from .errors import NoUsableFrames, StageError, SvgRetargetError
from .job import Job


def _guarded(step, method, job: Job):
    """``method(job)``, its failures as one :class:`StageError` naming the stage."""
    try:
        return method(job)
    except SvgRetargetError:
        raise
    except Exception as exc:
        raise StageError(f"stage {step.use!r} failed: {type(exc).__name__}: {exc}") from exc


def call_stage(step, cls, stage, job: Job) -> Job:
    """``stage(job)``, its failures as one :class:`StageError` naming the stage, its result checked."""
    out = _guarded(step, stage, job)
    if not isinstance(out, Job):
        raise StageError(f"stage {step.use!r} returned {type(out).__name__}, expected a Job")
    return out


#: The stages of the run being spread over processes, and the fields to send back: set before
#: the worker processes are forked, so that they inherit them (stage classes need not pickle).
_FORKED: list = []


def run_batch(part: Job, stages: list | None = None, provided: set | None = None, sink=None) -> tuple:
    """Run the streaming stages on one batch: ``(fields provided, or None, stage log, skipped)``.
    In a worker process, the stages are those set in :data:`_FORKED` before the fork.

    ``sink`` is ``(step, cls, stage)`` of a writing stage with a ``prepare(job)``: the part of its
    work that needs only this batch is done here too, its value sent back as ``prepared``."""
    worker = stages is None
    if worker:
        stages, provided, sink = _FORKED[0]
    log: list = []
    try:
        for step, cls, stage in stages:
            t0 = time.perf_counter()
            part = call_stage(step, cls, stage, part)
            log.append((cls.name, time.perf_counter() - t0))
    except NoUsableFrames as exc:
        return None, log, exc.skipped
    part = drop_context(part)  # a stage that looks at neighbours has dropped them already
    # a worker sends back what the stages gave, not the frames: the reading process holds them
    fields = {n: getattr(part, n) for n in provided | {"frame_offset", "context"} | (set() if worker else {"frames"})}
    if sink is not None:
        step, cls, stage = sink
        t0 = time.perf_counter()
        fields["prepared"] = _guarded(step, stage.prepare, part)
        log.append((cls.name, time.perf_counter() - t0))
    return fields, log, part.skipped


def processed(job: Job, run: list, by_frames: bool, size: int, provided: set, total: int, context: int = 0,
              sink=None):
    """``(batch job or None, stage log, skipped)`` for each batch in order, computed here or, with
    ``spec.workers > 1``, in that many processes while this one reads the next batches; with a
    ``sink`` ``(step, cls)`` that has ``prepare``, each batch's ``prepared`` is its value."""
    import collections
    import multiprocessing

    progress = job.progress
    stages = [(step, cls, cls(step.config)) for step, cls in run]
    sink = (sink[0], sink[1], sink[1](sink[0].config)) if sink is not None and prepares(sink[1]) else None
    workers = worker_count(job.spec, total, size)
    # the batches are the unit of work now: no stage spreads its own chunks over processes
    one = dataclasses.replace(job.spec, workers=1) if dataclasses.is_dataclass(job.spec) else job.spec
    parts = frame_batches(dataclasses.replace(job, progress=None, spec=one), by_frames, size, context)

    def read():
        t0 = time.perf_counter()
        part = next(parts, None)  # reads the batch's frames when they stream from disk
        return part, ([("load", time.perf_counter() - t0)] if by_frames else [])

    from threadpoolctl import threadpool_limits

    # one BLAS thread: the capture's matrices are small, and a second thread only spins (the
    # 1000-frame capture: 0.65 s of wall either way, 0.76 against 1.32 s of CPU); with workers,
    # the cores are theirs
    if workers <= 1 or "fork" not in multiprocessing.get_all_start_methods():
        with threadpool_limits(1):
            while True:
                part, log = read()
                if part is None:
                    return
                if progress is not None:
                    o = part.frame_offset
                    part = dataclasses.replace(part, progress=lambda s, d, t, o=o: progress(s, o + d, total))
                fields, stage_log, skipped = run_batch(part, stages, provided, sink)
                yield (None if fields is None else dataclasses.replace(part, **fields, progress=None,
                                                                       spec=job.spec),
                       log + stage_log, skipped)
    from concurrent.futures import ProcessPoolExecutor

    _FORKED[:] = [(stages, provided, sink)]
    pending: collections.deque = collections.deque()
    # forked under the limit, each worker keeps one BLAS thread: one of N processes, a
    # multi-threaded BLAS in each would fight over the cores
    with threadpool_limits(1), ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork"),
                                                   initializer=_ignore_sigint) as pool:
        try:
            yield from _in_order(pool, read, pending, workers, job.spec, by_frames, progress, total)
        except BaseException:
            pool.shutdown(cancel_futures=True)  # a batch failed: the ones queued behind it need not run
            raise


def _ignore_sigint() -> None:
    """In a worker: leave Ctrl-C to the main process, which stops the pool (a worker would print
    its traceback)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _in_order(pool, read, pending, workers, spec, by_frames, progress, total):
    """Keep ``2 * workers`` batches in the pool (each worker has its next batch waiting while
    the results before are taken in), and yield their results in order."""
    done = 0
    while True:
        while len(pending) < 2 * workers:
            part, log = read()
            if part is None:
                break
            pending.append((part, log, pool.submit(run_batch, part)))
        if not pending:
            return
        part, log, future = pending.popleft()
        fields, stage_log, skipped = future.result()
        if fields is not None:  # the batch's own frames (no stage changes which frames a batch holds)
            fields["frames"] = drop_context(part).frames
        done += len(part.frames) - sum(part.context) if by_frames else rows_in(part)
        if progress is not None:
            progress("capture", done, total)
        yield (None if fields is None else dataclasses.replace(part, **fields, spec=spec),
               log + stage_log, skipped)


def prepares(cls) -> bool:
    """A writing stage whose ``prepare(job)`` does the part of its work that needs only one batch
    (where the batch was computed: a worker, when there are several); ``add`` finds the value
    in ``job.prepared``."""
    return callable(getattr(cls, "prepare", None))


def worker_count(spec, frames: int, per_task: int) -> int:
    """Processes to spread ``frames`` over in tasks of ``per_task``: ``spec.workers``, or one per
    core where it is 0; never more than there are tasks."""
    import os

    workers = getattr(spec, "workers", 1)
    if workers == 0:
        workers = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    return max(1, min(workers, -(-frames // per_task)))
