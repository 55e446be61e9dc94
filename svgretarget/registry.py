"""Stage discovery and checking: the installed entry points, ``module:Class`` paths, and the
order of a job's pipeline."""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import re
from importlib import metadata
from typing import Any

from .errors import ConfigError, StageError
from .job import Job

GROUP = "svgretarget.stages"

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
