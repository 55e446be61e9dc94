"""The job schema: typed, frozen dataclasses, and validation whose errors carry YAML paths.

Every problem is collected (not just the first) and reported as ``path: message``, for example
``pipeline[3].with.J: expected an integer >= 1, got 'two'``.
"""

from __future__ import annotations

import dataclasses
import difflib
import os
import types
import typing
from dataclasses import dataclass, field
from typing import Any, Literal

from .errors import ConfigError, JobInputError


#: Longest ``help`` of an option: one line of ``svgretarget stages``; the rest goes in ``more``.
HELP_CHARS = 100


def option(default: Any, help: str = "", *, more: str = "", min: float | None = None, max: float | None = None):
    """A config field with a default, a one-line help text (at most :data:`HELP_CHARS`), detail
    for the job reference (``more``, in docs/config.md) and optional numeric bounds."""
    kw = {"default_factory": lambda: default} if isinstance(default, (list, dict)) else {"default": default}
    return field(metadata={"help": help, "more": more, "min": min, "max": max}, **kw)


def required(help: str = "", *, more: str = ""):
    return field(metadata={"help": help, "more": more, "min": None, "max": None, "required": True})


def _type_name(tp) -> str:
    origin = typing.get_origin(tp)
    args = typing.get_args(tp)
    if tp is int:
        return "an integer"
    if tp is float:
        return "a number"
    if tp is bool:
        return "true or false"
    if tp is str:
        return "a string"
    if origin is Literal:
        return "one of " + ", ".join(repr(a) for a in args)
    if origin in (typing.Union, types.UnionType):
        names = [_type_name(a) for a in args if a is not type(None)]
        return " or ".join(names) + (" or null" if type(None) in args else "")
    if dataclasses.is_dataclass(tp):
        need = [f.name for f in dataclasses.fields(tp) if f.metadata.get("required")]
        rest = [f.name for f in dataclasses.fields(tp) if f.name not in need]
        return "a mapping with " + ", ".join(need) + (f" (and optional {', '.join(rest)})" if rest else "")
    if origin is tuple:
        plural = {int: "integers", float: "numbers", str: "strings", bool: "booleans"}
        return f"a list of {plural.get(args[0], 'values')}"
    return getattr(tp, "__name__", str(tp))


def _bounds(meta) -> str:
    lo, hi = meta.get("min"), meta.get("max")
    if lo is not None and hi is not None:
        return f" from {lo} to {hi}"
    if lo is not None:
        return f" >= {lo}"
    if hi is not None:
        return f" <= {hi}"
    return ""


def _coerce(value, tp, meta, path: str, errors: list[str]):
    """Check ``value`` against the annotation ``tp``; return it converted, or record an error."""
    origin = typing.get_origin(tp)
    args = typing.get_args(tp)
    bad = object()

    def fail():
        errors.append(f"{path}: expected {_type_name(tp)}{_bounds(meta)}, got {value!r}")
        return bad

    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        for a in args:
            if a is type(None):
                continue
            trial: list[str] = []
            out = _coerce(value, a, meta, path, trial)
            if not trial:
                return out
        return fail()
    if origin is Literal:
        return value if value in args else fail()
    if dataclasses.is_dataclass(tp):  # a mapping of options, as a member of a union
        if not isinstance(value, dict):
            return fail()
        return build(tp, value, path, errors)
    if origin is tuple:
        if not isinstance(value, (list, tuple)):
            return fail()
        out = []
        for i, item in enumerate(value):
            out.append(_coerce(item, args[0], meta, f"{path}[{i}]", errors))
        return tuple(out)
    if tp is bool:
        return value if isinstance(value, bool) else fail()
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            return fail()
    elif tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return fail()
        value = float(value)
    elif tp is str:
        if not isinstance(value, str):
            return fail()
        return value
    lo, hi = meta.get("min"), meta.get("max")
    if (lo is not None and value < lo) or (hi is not None and value > hi):
        return fail()
    return value


def build(cls, data, path: str, errors: list[str]):
    """Build the frozen dataclass ``cls`` from a mapping, appending every problem to ``errors``."""
    where = path or "the job"
    if data is None:
        data = {}
    if not isinstance(data, dict):
        errors.append(f"{where}: expected a mapping of options, got {data!r}")
        return None
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    kwargs = {}
    for key, value in data.items():
        sub = f"{path}.{key}" if path else str(key)
        if key not in fields:
            close = difflib.get_close_matches(str(key), list(fields), n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            allowed = ", ".join(fields) or "none"
            errors.append(f"{sub}: unknown key{hint}; allowed: {allowed}")
            continue
        f = fields[key]
        tp = hints[key]
        if dataclasses.is_dataclass(tp):
            kwargs[key] = build(tp, value, sub, errors)
        else:
            kwargs[key] = _coerce(value, tp, f.metadata, sub, errors)
    for name, f in fields.items():
        if name not in kwargs and f.metadata.get("required"):
            errors.append(f"{path + '.' if path else ''}{name}: required key is missing")
        if name not in kwargs and dataclasses.is_dataclass(hints[name]) and f.default is dataclasses.MISSING \
                and f.default_factory is dataclasses.MISSING:
            kwargs[name] = build(hints[name], {}, f"{path}.{name}" if path else name, errors)
    if any(v is None and not _optional(hints[k]) for k, v in kwargs.items()):
        return None
    try:
        return cls(**kwargs)
    except TypeError:
        return None


def _optional(tp) -> bool:
    return type(None) in typing.get_args(tp)


def describe(cls, detail: bool = False) -> list[tuple[str, str, Any, str]]:
    """``(name, type, default, help)`` of each option of a config dataclass (``detail``: the help
    with its ``more``, as the job reference has it)."""
    hints = typing.get_type_hints(cls)
    rows = []
    for f in dataclasses.fields(cls):
        default = f.default if f.default is not dataclasses.MISSING else (
            f.default_factory() if f.default_factory is not dataclasses.MISSING else None)
        help_, more = f.metadata.get("help", ""), f.metadata.get("more", "")
        if detail and more:
            help_ = f"{help_}; {more}"
        rows.append((f.name, _type_name(hints[f.name]) + _bounds(f.metadata), default, help_))
    return rows


@dataclass(frozen=True)
class KeyFrames:
    """Source keys taken from the frames themselves: ``source.keys: {frames: [1, 12, 30]}``."""

    frames: tuple[int, ...] = required("1-based numbers of the frames that are the key poses")
    align: bool = option(True, "move each key frame onto the first listed one (false: each key in its frame's "
                               "own pose)",
                         more="it moves all its parts, by the similarity that best maps its main outline onto the "
                              "first listed frame's, the smaller rotation of rival fits: the frames seen in one "
                              "orientation and size, as drawn key poses are, and as `svgretarget keys` draws "
                              "the guides")


@dataclass(frozen=True)
class SourceSpec:
    keys: str | KeyFrames = required("SVG whose layers (or top-level groups) are the source key poses; or "
                                     "images; or frames",
                                     more="images: a folder, glob or GIF; frames: {frames: [1, 12, 30]}, "
                                          "frames of source.frames")
    frames: str = required("SVG with one layer per frame, a folder or glob of SVG files; or images, GIF, "
                           "video, Lottie",
                           more="raster: a folder or glob of images, an animated GIF, a video (MP4, WebM, MOV), "
                                "traced (docs/raster.md); a Lottie file (.json), drawn by the lottie package")
    parts: tuple[str, ...] | None = option(None, "labels or ids of the source parts that drive the "
                                                 "capture (default: every closed outline)")


@dataclass(frozen=True)
class TargetSpec:
    keys: str = required("SVG with the target character in the same key poses")


@dataclass(frozen=True)
class OutputSpec:
    frames: str | None = option(None, "folder for frame-0001.svg, frame-0002.svg, ...")
    animation: str | None = option(None, "file for one animated SVG (SMIL)")
    layered: str | None = option(None, "file for one Inkscape SVG with a layer per frame")
    motion: str | None = option(None, "file for the captured motion (JSON), to apply to other targets")
    fps: float = option(12.0, "frames per second of the animations (SMIL and Lottie)", min=0.001)
    lottie: str | None = option(None, "file for one Lottie animation (JSON), a shape layer per part")
    video: str | None = option(None, "file for a review video of the retargeted frames (.mp4, .webm, .gif); "
                                     "needs the render extra", more="drawn by resvg")
    png: str | None = option(None, "folder for frame-0001.png, ...: the retargeted frames drawn by resvg; "
                                   "needs the render extra")
    side_by_side: bool = option(False, "the video and PNG frames show source | result in one picture")


@dataclass(frozen=True)
class StageSpec:
    """One pipeline step: the stage's name or ``module:Class``, its validated config, and the stage
    class it was validated against (from the caller's registry; ``None`` for a step made by hand).
    The class takes no part in comparisons or digests."""

    use: str
    config: Any
    stage: Any = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class JobSpec:
    """A validated job. Paths are absolute (relative ones resolved against the YAML's folder)."""

    source: SourceSpec | None  # None when a saved motion is applied
    target: TargetSpec
    output: OutputSpec
    pipeline: tuple
    base_dir: str = "."
    force: bool = False  # overwrite files svgretarget did not write (command line only)
    skip_bad_frames: bool = False  # report and skip frames that cannot be used (command line only)
    workers: int = 1  # processes the frames are spread over; 0: one per core (command line only)


DEFAULT_PIPELINE = ("load", "sample", "register", "fourier", "multiscale", "retarget", "write")
#: The stage put after ``load`` in the default pipeline when the source is raster (docs/raster.md).
RASTER_STAGE = "trace"


def _abs(base: str, p: str | None) -> str | None:
    if p is None:
        return None
    p = os.path.expanduser(p)
    return p if os.path.isabs(p) else os.path.normpath(os.path.join(base, p))


def parse_job(data, base_dir: str = ".", source: str | None = None, registry=None,
              check: bool = True) -> JobSpec:
    """Validate a job mapping (as loaded from YAML) into a :class:`JobSpec`.

    Raises
    ------
    ConfigError
        With every problem found, each with the path of its key.
    """
    from .pipeline import StageRegistry

    registry = registry or StageRegistry.installed()
    errors: list[str] = []
    if not isinstance(data, dict):
        raise ConfigError([f"the job: expected a mapping with source, target, output, got {data!r}"], source)
    raw_pipeline = data.get("pipeline")
    top = dict(data)
    top.pop("pipeline", None)
    top_fields = {"source", "target", "output"}
    for key in list(top):
        if key not in top_fields:
            close = difflib.get_close_matches(str(key), sorted(top_fields | {"pipeline"}), n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            errors.append(f"{key}: unknown key{hint}; allowed: source, target, output, pipeline")
            top.pop(key)
    src = build(SourceSpec, top.get("source"), "source", errors) if "source" in top else None
    if "source" not in top:
        errors.append("source: required key is missing")
    tgt = build(TargetSpec, top.get("target"), "target", errors) if "target" in top else None
    if "target" not in top:
        errors.append("target: required key is missing")
    out = build(OutputSpec, top.get("output") or {}, "output", errors)
    if out is not None and not (out.frames or out.animation or out.layered or out.motion or out.lottie
                                or out.video or out.png):
        errors.append("output: nothing to write: give output.frames, animation, layered, lottie, motion, "
                      "video or png")
    if out is not None:
        from .io.render import problems

        errors.extend(problems(out.video, out.png))
    steps = []
    raster = src is not None and _is_raster_source(src, os.path.abspath(base_dir))
    items = DEFAULT_PIPELINE if raw_pipeline is None else raw_pipeline
    if raster and raw_pipeline is None:  # raster frames or keys: traced after they are read
        items = items[:1] + (RASTER_STAGE,) + items[1:]
    if not isinstance(items, (list, tuple)) or not items:
        errors.append(f"pipeline: expected a non-empty list of stages, got {raw_pipeline!r}")
        items = ()
    for i, item in enumerate(items):
        path = f"pipeline[{i}]"
        if isinstance(item, str):
            item = {"use": item}
        if not isinstance(item, dict) or "use" not in item:
            errors.append(f"{path}: expected a stage name or a mapping with 'use' (and optional 'with'), got {item!r}")
            continue
        extra = set(item) - {"use", "with"}
        if extra:
            errors.append(f"{path}.{sorted(extra)[0]}: unknown key; allowed: use, with")
        try:
            stage_cls = registry.get(str(item["use"]))
        except Exception as exc:  # StageError: message lists what is installed
            errors.append(f"{path}.use: {exc}")
            continue
        cfg = build(stage_cls.Config, item.get("with") or {}, f"{path}.with", errors)
        steps.append(StageSpec(str(item["use"]), cfg, stage_cls))
    if raster and steps and not any("frames" in (s.stage.provides if s.stage else ()) for s in steps[1:]):
        errors.append(f"pipeline: the source is raster, so it needs a tracing stage after {steps[0].use!r} "
                      f"(add {RASTER_STAGE!r}, or leave pipeline out)")
    if errors:
        raise ConfigError(errors, source)
    base = os.path.abspath(base_dir)
    src = dataclasses.replace(src, keys=src.keys if isinstance(src.keys, KeyFrames) else _abs(base, src.keys),
                              frames=_abs(base, src.frames))
    tgt = dataclasses.replace(tgt, keys=_abs(base, tgt.keys))
    out = dataclasses.replace(out, frames=_abs(base, out.frames), animation=_abs(base, out.animation),
                              layered=_abs(base, out.layered), motion=_abs(base, out.motion),
                              lottie=_abs(base, out.lottie), video=_abs(base, out.video),
                              png=_abs(base, out.png))
    job = JobSpec(src, tgt, out, tuple(steps), base)
    if check:
        from .pipeline import check_order

        check_order(job, registry, source)
    return job


def _is_raster_source(src: SourceSpec, base: str) -> bool:
    """Whether the source frames or keys are images or video (resolved against ``base``)."""
    from .io.raster import is_raster

    paths = [src.frames] + ([] if isinstance(src.keys, KeyFrames) else [src.keys])
    return any(isinstance(p, str) and is_raster(_abs(base, p)) for p in paths)


def load_job(path: str, registry=None) -> JobSpec:
    """Read and validate a YAML job file."""
    import yaml

    try:
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
    except FileNotFoundError:
        raise ConfigError(["no such file"], path) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError([f"cannot read: {exc}"], path) from None
    try:
        data = yaml.safe_load(text)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else "?"
        raise ConfigError([f"YAML syntax error at {where}: {exc.problem}"], path) from None
    except yaml.YAMLError as exc:
        raise ConfigError([f"YAML error: {exc}"], path) from None
    return parse_job(data, os.path.dirname(os.path.abspath(path)), path, registry)


def _unreadable(path: str, folder_ok: bool) -> str | None:
    """What keeps an input from being read, or None: missing, unreadable, a folder where a file
    is needed, a pattern that matches nothing."""
    if not os.path.exists(path) and any(ch in path for ch in "*?["):
        import glob as globmod

        found = sorted(f for f in globmod.glob(path) if os.path.isfile(f))
        if not found:
            return f"{path}: no files match this pattern"
        return next((problem for problem in (_unreadable(f, False) for f in found) if problem), None)
    if not os.path.exists(path):
        return f"{path}: no such file"
    if os.path.isdir(path):
        if not folder_ok:
            return f"{path}: is a folder, expected a file"
        return None if os.access(path, os.R_OK | os.X_OK) else f"{path}: cannot read the folder"
    try:
        with open(path, "rb"):
            pass
    except OSError as exc:
        return f"{path}: cannot read: {exc.strerror or exc}"
    return None


def input_problems(spec: JobSpec) -> list[str]:
    """``KEY: PATH: problem`` for each input of a job that does not exist or cannot be read
    (the keys of a saved motion, ``source`` None, have no source files)."""
    items = []
    if spec.source is not None:
        if isinstance(spec.source.keys, str):
            items.append(("source.keys", spec.source.keys, True))  # a folder of images may be the keys
        items.append(("source.frames", spec.source.frames, True))
    items.append(("target.keys", spec.target.keys, False))
    return [f"{key}: {problem}" for key, path, folder_ok in items
            if (problem := _unreadable(path, folder_ok)) is not None]


def check_job(pjob, force: bool = False, source: str | None = None, outputs: list[str] | None = None) -> None:
    """Everything a job needs from the disk, checked before anything runs: every input there and
    readable, every output place fit for its kind, and nothing svgretarget did not write in the
    way (unless ``force``). ``pjob`` is the pipeline ``Job`` to run (a spec alone will do);
    ``source`` names the job file in the errors; ``outputs``: the files a command writes instead
    of the job's outputs (``capture -o``).

    Raises
    ------
    JobInputError
        Listing every input and output place at fault, each with its key.
    InputError
        Naming the files that would be overwritten.
    """
    from . import output_kinds
    from .io import manifest

    if isinstance(pjob, JobSpec):
        from .job import Job

        pjob = Job(spec=pjob)
    problems = input_problems(pjob.spec)
    if outputs is None:
        problems += output_kinds.place_problems(pjob.spec.output)
    if problems:
        raise JobInputError(problems, source)
    if not force:  # (planning counts the frames: not for nothing)
        manifest.check(output_kinds.existing_planned(pjob) if outputs is None else outputs, force)


def reference_markdown(registry=None, only: str | None = "svgretarget") -> str:
    """The job reference in markdown: the top-level keys, then every stage's options.

    Parameters
    ----------
    only : str, optional
        Keep the stages of this distribution (the built-in ones by default); ``None`` keeps all.
    """
    from .pipeline import StageRegistry

    registry = registry or StageRegistry.installed()

    def table(cls) -> list[str]:
        rows = ["| key | type | default | meaning |", "|---|---|---|---|"]
        for name, tp, default, help_ in describe(cls, detail=True):
            shown = "required" if default is None and "null" not in tp and tp != "None" else repr(default)
            rows.append(f"| `{name}` | {tp} | `{shown}` | {help_} |")
        return rows

    out = ["# Job reference", "",
           "Generated by `svgretarget stages --markdown`; CI checks that this file is current.", "",
           "A job is a YAML mapping with `source`, `target`, `output` and, optionally, `pipeline`.",
           "Relative paths are relative to the YAML file.", ""]
    for key, cls in (("source", SourceSpec), ("target", TargetSpec), ("output", OutputSpec)):
        out += [f"## `{key}`", ""] + table(cls) + [""]
        if cls is SourceSpec:
            out += ["`source.keys` as frames of the clip, `{frames: [8, 13, 24]}`:", ""] + table(KeyFrames) + [""]
    out += ["## `pipeline`", "",
            "An ordered list of stages; each item is a stage name, or `{use: NAME, with: {OPTION: VALUE}}`;",
            "`use` may also be `package.module:Class`. Left out, the default pipeline:",
            "`" + ", ".join(DEFAULT_PIPELINE) + "`;",
            f"with raster source frames or keys, `{RASTER_STAGE}` comes after `load` (docs/raster.md).", ""]
    for name in registry.names():
        if only and not registry.origin(name).startswith(only + " "):
            continue
        cls = registry.get(name)
        doc = (cls.__doc__ or "").strip().splitlines()
        out += [f"### `{name}`", "", doc[0] if doc else "", "",
                f"Reads `{', '.join(cls.requires)}`; provides `{', '.join(cls.provides)}`.", ""]
        out += (table(cls.Config) if dataclasses.fields(cls.Config) else ["No options."]) + [""]
    return "\n".join(out).rstrip() + "\n"
