"""The stage protocol, stage discovery and the runner.

A stage is a class with

* ``name`` (str) and ``Config`` (a frozen dataclass of its options, all with defaults);
* ``requires`` and ``provides``: names of :class:`Job` fields it reads and fills;
* ``__init__(self, config)`` and ``__call__(self, job) -> Job``, returning a new job
  (``dataclasses.replace``), never ``None``.

Stages are found through the entry-point group ``svgretarget.stages`` (the built-in ones too) or
named ``package.module:Class`` in a job. Each is checked when it is loaded, not when it first runs.
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import time
from dataclasses import dataclass, field
from importlib import metadata
from typing import Any, Callable, ClassVar, Protocol, runtime_checkable

from .errors import ConfigError, StageError, SvgRetargetError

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
    page: Any = None  # Page of the source frames
    source_samples: Any = None  # complex (K, P, N): the closed source outlines in each key
    frame_samples: Any = None  # complex (F, P, N); the register stage replaces them by frame_desc
    target_samples: Any = None  # complex (K, P, N): every target contour in each key
    target_layout: tuple = ()  # PartLayout per target part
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


@runtime_checkable
class Stage(Protocol):
    name: ClassVar[str]
    Config: ClassVar[type]
    requires: ClassVar[tuple[str, ...]]
    provides: ClassVar[tuple[str, ...]]

    def __call__(self, job: Job) -> Job: ...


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
        eps = metadata.entry_points(group=GROUP)
        return cls({ep.name: ep for ep in sorted(eps, key=lambda e: e.name)})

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


def run_from(job: Job, registry: StageRegistry | None = None) -> Job:
    """Run ``job.spec.pipeline`` on a job whose earlier fields may already be filled."""
    registry = registry or StageRegistry.installed()
    for step in job.spec.pipeline:
        cls = registry.get(step.use)
        stage = cls(step.config)
        t0 = time.perf_counter()
        try:
            out = stage(job)
        except SvgRetargetError:
            raise
        except Exception as exc:
            raise StageError(f"stage {step.use!r} failed: {type(exc).__name__}: {exc}") from exc
        if not isinstance(out, Job):
            raise StageError(f"stage {step.use!r} returned {type(out).__name__}, expected a Job")
        job = dataclasses.replace(out, log=out.log + ((cls.name, time.perf_counter() - t0),))
    return job
