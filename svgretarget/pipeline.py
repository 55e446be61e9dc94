"""The stage protocol, stage discovery and the runner.

A stage is a class with

* ``name`` (str) and ``Config`` (a frozen dataclass of its options, all with defaults);
* ``requires`` and ``provides``: names of :class:`Job` fields it reads and fills;
* ``__init__(self, config)`` and ``__call__(self, job) -> Job``, returning a new job
  (``dataclasses.replace``), never ``None``.

Stages are found through the entry-point group ``svgretarget.stages`` (the built-in ones too) or
named ``package.module:Class`` in a job. Each is checked when it is loaded, not when it first runs.

Two optional parts let a long sequence stream: ``streams = True`` says a stage is a map over
frames (the runner may give it one batch of frames at a time), and ``begin``, ``add`` and
``finish`` let a writing stage take the batches as they are done (see :func:`run_from`).
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import re
import time
from dataclasses import dataclass, field
from importlib import metadata
from typing import Any, Callable

from .errors import ConfigError, NoUsableFrames, StageError, SvgRetargetError

GROUP = "svgretarget.stages"


@dataclass(frozen=True)
class PartLayout:
    """How one target part is written back: its label and style, and per subpath whether it is
    closed and whether it ran the negative way (a hole, for the nonzero fill rule)."""

    label: str
    style: tuple
    closed: tuple
    reversed: tuple


@dataclass(frozen=True)
class Job:
    """Everything a run knows, passed from stage to stage. Arrays are numpy; see each stage."""

    spec: Any
    source_keys: Any = None  # svgretarget.io.svgread.Document
    target_keys: Any = None  # Document
    frames: Any = ()  # the frames' Drawings, a sequence (svgretarget.io.svgread.FrameSource reads lazily)
    frame_numbers: tuple = ()  # 1-based source number of each frame kept (others were skipped)
    frame_labels: tuple = ()  # label of each frame kept
    capture_digest: str = ""  # of the capture's inputs and settings (set when a motion is applied)
    key_labels: tuple = ()  # the source key labels of an applied motion
    motion_file: str = ""  # the motion file applied, for messages
    skipped: tuple = ()  # (frame label, reason) of frames skipped
    frame_offset: int = 0  # index of frames[0] in the whole sequence (set by the runner for a batch)
    context: tuple = (0, 0)  # frames of a batch before and after its own, for stages that look at neighbours
    page: Any = None  # Page of the source frames
    source_samples: Any = None  # complex (K, P, N): the closed source outlines in each key
    frame_samples: Any = None  # complex (F, P, N); the register stage replaces them by frame_desc
    target_samples: Any = None  # complex (K, P, N): every target contour in each key
    target_layout: tuple = ()  # PartLayout per target part
    target_nodes: Any = None  # per key, per target contour: (u, turn) of the drawn nodes, or None (see sample)
    target_shifts: Any = None  # (K, P) samples each target key was shifted by to register it
    source_desc: Any = None  # registered source key descriptors (K, P, N)
    frame_desc: Any = None  # frame descriptors (F, P, N)
    target_desc: Any = None  # registered target key descriptors (K, P, N)
    similarity: Any = None  # svgretarget.core.similarity.SimilarityFit
    fit: Any = None  # svgretarget.core.weights.Fit
    result: Any = None  # complex (F, P, M): retargeted target contours
    result_desc: Any = None  # complex (F, P, N): their descriptors
    written: tuple = ()  # paths written
    log: tuple = ()  # (stage, seconds) per stage run
    progress: Callable | None = field(default=None, compare=False, repr=False)

    def tick(self, stage: str, done: int, total: int) -> None:
        """Report progress (for a progress bar), if anyone listens."""
        if self.progress is not None:
            self.progress(stage, done, total)


_JOB_FIELDS = {f.name for f in dataclasses.fields(Job)}


def validate_stage(cls, where: str) -> type:
    """Check that ``cls`` is a usable stage; raise :class:`StageError` naming what is wrong."""
    if not inspect.isclass(cls):
        raise StageError(f"{where}: expected a stage class, got {cls!r}")
    problems = []
    if not isinstance(getattr(cls, "name", None), str):
        problems.append("a 'name' string")
    cfg = getattr(cls, "Config", None)
    if not (inspect.isclass(cfg) and dataclasses.is_dataclass(cfg)):
        problems.append("a 'Config' dataclass")
    elif not cfg.__dataclass_params__.frozen:
        problems.append("a frozen 'Config' (@dataclass(frozen=True))")
    else:
        for f in dataclasses.fields(cfg):
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                problems.append(f"a default for Config option {f.name!r}")
    for attr in ("requires", "provides"):
        val = getattr(cls, attr, None)
        if not isinstance(val, tuple) or not all(isinstance(v, str) for v in val):
            problems.append(f"'{attr}' as a tuple of Job field names")
        else:
            unknown = [v for v in val if v not in _JOB_FIELDS]
            if unknown:
                problems.append(f"'{attr}' naming Job fields (unknown: {', '.join(unknown)})")
    if not callable(getattr(cls, "__call__", None)):
        problems.append("a __call__(self, job) method")
    else:
        try:
            params = list(inspect.signature(cls.__call__).parameters)
        except (TypeError, ValueError):
            params = []
        if len(params) != 2:
            problems.append("__call__(self, job) with exactly one argument")
    if problems:
        raise StageError(f"{where}: not a valid stage: it needs " + "; ".join(problems))
    return cls


class StageRegistry:
    """Stages by name: the installed entry points, plus ``module:Class`` paths on demand."""

    def __init__(self, entries: dict[str, Any]):
        self._entries = dict(entries)  # name -> EntryPoint or class
        self._loaded: dict[str, type] = {}

    @classmethod
    def installed(cls) -> "StageRegistry":
        """The stages of every installed distribution's ``svgretarget.stages`` entry points.

        Raises
        ------
        StageError
            When two distributions export the same stage name (as pluggy's ``register`` refuses a
            name already taken): one would silently replace the other.
        """
        entries: dict[str, Any] = {}
        clashes = []
        for ep in sorted(metadata.entry_points(group=GROUP), key=lambda e: (e.name, _dist_name(e))):
            if ep.name in entries and _dist_name(entries[ep.name]) != _dist_name(ep):
                first = entries[ep.name]
                clashes.append(f"stage {ep.name!r} is exported by two distributions: {_owner(first)} "
                               f"({first.value}) and {_owner(ep)} ({ep.value})")
            entries.setdefault(ep.name, ep)
        if clashes:
            raise StageError("; ".join(clashes) + "; uninstall one of them or rename its entry point")
        return cls(entries)

    def names(self) -> list[str]:
        return sorted(self._entries)

    def origin(self, name: str) -> str:
        """The distribution (package) a stage comes from."""
        ep = self._entries.get(name)
        dist = getattr(ep, "dist", None)
        if dist is not None:
            return f"{dist.name} {dist.version}"
        return "(module path)" if ":" in name else "(registered in code)"

    def get(self, name: str) -> type:
        if name in self._loaded:
            return self._loaded[name]
        if name in self._entries:
            ep = self._entries[name]
            where = f"stage {name!r} (entry point {getattr(ep, 'value', ep)!r})"
            try:
                obj = ep.load() if hasattr(ep, "load") else ep
            except Exception as exc:
                raise StageError(f"{where}: cannot be loaded: {type(exc).__name__}: {exc}") from None
        elif ":" in name:
            module, _, attr = name.partition(":")
            where = f"stage {name!r}"
            try:
                obj = getattr(importlib.import_module(module), attr)
            except ModuleNotFoundError as exc:
                raise StageError(f"{where}: no module named {exc.name!r}") from None
            except AttributeError:
                raise StageError(f"{where}: module {module!r} has no {attr!r}") from None
            except Exception as exc:
                raise StageError(f"{where}: importing {module!r} failed: {type(exc).__name__}: {exc}") from None
        else:
            import difflib

            close = difflib.get_close_matches(name, self.names(), n=1)
            hint = f"did you mean {close[0]!r}? " if close else ""
            raise StageError(f"unknown stage {name!r}; {hint}installed: {', '.join(self.names())} "
                             "(or give package.module:Class)")
        self._loaded[name] = validate_stage(obj, where)
        return self._loaded[name]


def _dist_name(ep) -> str:
    dist = getattr(ep, "dist", None)
    # PEP 503 names: "svgretarget_smooth" and "SVGRetarget-Smooth" are one distribution
    return "" if dist is None else re.sub(r"[-_.]+", "-", dist.name).lower()


def _owner(ep) -> str:
    dist = getattr(ep, "dist", None)
    return "an unknown distribution" if dist is None else f"{dist.name} {dist.version}"


def check_order(spec, registry: StageRegistry, source: str | None = None) -> None:
    """Each stage's ``requires`` must be provided by a stage before it."""
    have = {"spec", "progress", "log"}
    errors = []
    for i, step in enumerate(spec.pipeline):
        cls = registry.get(step.use)
        missing = [r for r in cls.requires if r not in have]
        if missing:
            errors.append(f"pipeline[{i}].use: stage {step.use!r} needs {', '.join(missing)}, "
                          "which no stage before it provides")
        have.update(cls.provides)
    if errors:
        raise ConfigError(errors, source)


def split_capture(spec, registry: StageRegistry | None = None) -> tuple[tuple, tuple]:
    """The pipeline cut after the last stage that provides ``fit``: (capture, retarget-and-write)."""
    registry = registry or StageRegistry.installed()
    cut = 0
    for i, step in enumerate(spec.pipeline):
        if "fit" in registry.get(step.use).provides:
            cut = i + 1
    return tuple(spec.pipeline[:cut]), tuple(spec.pipeline[cut:])


def output_steps(spec, registry: StageRegistry | None = None) -> tuple:
    """The stages that turn a captured motion into outputs: from the first that needs ``fit``
    without providing it (``retarget``) on. The same for a run and for applying a saved motion."""
    registry = registry or StageRegistry.installed()
    for i, step in enumerate(spec.pipeline):
        cls = registry.get(step.use)
        if "fit" in cls.requires and "fit" not in cls.provides:
            return tuple(spec.pipeline[i:])
    return ()


def settings(steps) -> list[str]:
    """Canonical text of stages and their options, for digests."""
    return [f"{s.use}={s.config!r}" for s in steps]


def run(spec, registry: StageRegistry | None = None, progress: Callable | None = None) -> Job:
    """Run a validated job's pipeline and return the final :class:`Job`."""
    return run_from(Job(spec=spec, progress=progress), registry)


#: Frames per batch when the runner streams: a multiple of the capture stages' chunk (128), so a
#: frame is fitted in the same company as in one whole pass, and the bytes are the same.
BATCH = 256

#: Job fields with a row per kept frame (``frames`` holds every frame drawn, skipped ones too).
ROW_FIELDS = ("frame_samples", "frame_desc", "similarity", "fit", "result", "result_desc", "frame_numbers",
              "frame_labels")

#: What a writing stage's final call still gets of the frames: the motion, and which frames.
KEPT_FOR_SINK = ("fit", "frame_numbers", "frame_labels")


def streams(cls) -> bool:
    """A stage that is a map over frames: run on a batch of frames it gives those frames' rows."""
    return bool(getattr(cls, "streams", False))


def is_sink(cls) -> bool:
    """A writing stage that takes the frames batch by batch: ``begin(job)``, ``add(state, batch)``
    for each batch, ``finish(state, job) -> Job``."""
    return all(callable(getattr(cls, m, None)) for m in ("begin", "add", "finish"))


def _call(step, cls, stage, job: Job) -> Job:
    try:
        out = stage(job)
    except SvgRetargetError:
        raise
    except Exception as exc:
        raise StageError(f"stage {step.use!r} failed: {type(exc).__name__}: {exc}") from exc
    if not isinstance(out, Job):
        raise StageError(f"stage {step.use!r} returned {type(out).__name__}, expected a Job")
    return out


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
        out = _call(step, cls, cls(step.config), job)
        job = dataclasses.replace(out, log=_logged(out.log, cls.name, time.perf_counter() - t0))
        i += 1
    return job


def _rows(job: Job) -> int:
    """Frames (rows) in the job's per-frame arrays, 0 if it has none yet."""
    for name in ("frame_samples", "frame_desc", "similarity", "fit", "result", "result_desc"):
        v = getattr(job, name)
        if v is not None:
            return (v.weights if name == "fit" else getattr(v, "scale", v)).shape[0]
    return 0


def _splittable(job: Job, first) -> bool:
    return ("frames" in first.requires and len(job.frames) > 0) or _rows(job) > 0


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


def _batches(job: Job, by_frames: bool, size: int, context: int = 0):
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
    :func:`_batches`): rows are in frame order, and ``frame_numbers`` says whose they are."""
    before, after = job.context
    rows = _rows(job)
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
    for start in range(0, _rows(job), size):
        rows = slice(start, start + size)
        yield dataclasses.replace(job, **{n: take_rows(getattr(job, n), rows) for n in ROW_FIELDS},
                                  frame_offset=start, skipped=(), log=())


def _stream(job: Job, run: list, sink, size: int, wanted: set | None = None) -> Job:
    """Run stages that stream on batches; feed a sink, or join the batches' rows (those
    ``wanted``, or all)."""
    by_frames = "frames" in run[0][1].requires and len(job.frames) > 0
    total = len(job.frames) if by_frames else _rows(job)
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
    for part, batch_log, batch_skipped in _processed(job, run, by_frames, size, provided, total, context):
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
                                                for n in ROW_FIELDS})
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


#: The stages of the run being spread over processes, and the fields to send back: set before
#: the worker processes are forked, so that they inherit them (stage classes need not pickle).
_FORKED: list = []


def _run_batch(part: Job, stages: list | None = None, provided: set | None = None) -> tuple:
    """Run the streaming stages on one batch: ``(fields provided, or None, stage log, skipped)``.
    In a worker process, the stages are those set in :data:`_FORKED` before the fork."""
    if stages is None:
        stages, provided = _FORKED[0]
    log: list = []
    try:
        for step, cls, stage in stages:
            t0 = time.perf_counter()
            part = _call(step, cls, stage, part)
            log.append((cls.name, time.perf_counter() - t0))
    except NoUsableFrames as exc:
        return None, log, exc.skipped
    part = drop_context(part)  # a stage that looks at neighbours has dropped them already
    return {n: getattr(part, n) for n in provided | {"frames", "frame_offset", "context"}}, log, part.skipped


def _processed(job: Job, run: list, by_frames: bool, size: int, provided: set, total: int, context: int = 0):
    """``(batch job or None, stage log, skipped)`` for each batch in order, computed here or, with
    ``spec.workers > 1``, in that many processes while this one reads the next batches."""
    import collections
    import multiprocessing

    progress = job.progress
    stages = [(step, cls, cls(step.config)) for step, cls in run]
    workers = worker_count(job.spec, total, size)
    # the batches are the unit of work now: no stage spreads its own chunks over processes
    one = dataclasses.replace(job.spec, workers=1) if dataclasses.is_dataclass(job.spec) else job.spec
    parts = _batches(dataclasses.replace(job, progress=None, spec=one), by_frames, size, context)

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
                fields, stage_log, skipped = _run_batch(part, stages, provided)
                yield (None if fields is None else dataclasses.replace(part, **fields, progress=None,
                                                                       spec=job.spec),
                       log + stage_log, skipped)
    from concurrent.futures import ProcessPoolExecutor

    _FORKED[:] = [(stages, provided)]
    pending: collections.deque = collections.deque()
    with threadpool_limits(1), ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork"),
                                                   initializer=single_threaded) as pool:
        try:
            yield from _in_order(pool, read, pending, workers, job.spec, by_frames, progress, total)
        except BaseException:
            pool.shutdown(cancel_futures=True)  # a batch failed: the ones queued behind it need not run
            raise


def _in_order(pool, read, pending, workers, spec, by_frames, progress, total):
    """Keep ``workers + 1`` batches in the pool, and yield their results in order."""
    done = 0
    while True:
        while len(pending) <= workers:
            part, log = read()
            if part is None:
                break
            pending.append((part, log, pool.submit(_run_batch, part)))
        if not pending:
            return
        part, log, future = pending.popleft()
        fields, stage_log, skipped = future.result()
        done += len(part.frames) - sum(part.context) if by_frames else _rows(part)
        if progress is not None:
            progress("capture", done, total)
        yield (None if fields is None else dataclasses.replace(part, **fields, spec=spec),
               log + stage_log, skipped)


def worker_count(spec, frames: int, per_task: int) -> int:
    """Processes to spread ``frames`` over in tasks of ``per_task``: ``spec.workers``, or one per
    core where it is 0; never more than there are tasks."""
    import os

    workers = getattr(spec, "workers", 1)
    if workers == 0:
        workers = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    return max(1, min(workers, -(-frames // per_task)))


def single_threaded() -> None:
    # each worker is one of N processes: a multi-threaded BLAS in each would fight over the cores
    from threadpoolctl import threadpool_limits

    threadpool_limits(1)
