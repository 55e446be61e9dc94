"""Stages at the edges: ``load`` reads the three SVG inputs, ``write`` writes frames and animation."""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass
from typing import Literal

from svgretarget.config import option
from svgretarget.core.curves import hermite, segments_for
from svgretarget.errors import InputError
from svgretarget import __version__
from svgretarget.io import manifest, motion, svgread
from svgretarget.io.provenance import capture_digest, output_digest
from svgretarget.io.svgout import (OutPart, animation_svg, atomic_write, frame_svg, layered_svg, metadata,
                                   with_path_data)
from svgretarget.pipeline import Job, output_steps, settings, split_capture


@dataclass(frozen=True)
class LoadConfig:
    include_hidden_layers: bool = option(True, "count layers hidden in Inkscape as poses (elements "
                                               "hidden inside a layer are always skipped)")


def _pair_keys(sl: list[str], where: str, tgt: svgread.Document) -> svgread.Document:
    """Target keys in the source keys' order (``sl``, their labels, from ``where``): by label
    when both label them alike, else by order."""
    if len(sl) != len(tgt.layers):
        raise InputError(f"key count mismatch: {where} has {len(sl)} key poses, "
                         f"{tgt.path} has {len(tgt.layers)}")
    order = svgread.match_labels(sl, [d.label for d in tgt.layers])
    return dataclasses.replace(tgt, layers=tuple(tgt.layers[i] for i in order))


class Load:
    """Read source keys, source frames (layered file, folder or glob) and target keys."""

    name = "load"
    Config = LoadConfig
    requires = ("spec",)
    provides = ("source_keys", "target_keys", "frames", "page")

    def __init__(self, config: LoadConfig):
        self.config = config

    def __call__(self, job: Job) -> Job:
        spec = job.spec
        hidden = self.config.include_hidden_layers
        tgt = svgread.read_layers(spec.target.keys, hidden)
        if spec.source is None:  # applying a saved motion: the target alone, keyed like the motion
            return dataclasses.replace(job, target_keys=_pair_keys(list(job.key_labels), job.motion_file, tgt))
        src = svgread.read_layers(spec.source.keys, hidden)
        tgt = _pair_keys([d.label for d in src.layers], src.path, tgt)
        # frames are read one at a time as the sample stage asks for them
        frames = svgread.FrameSource(spec.source.frames, hidden, tolerant=spec.skip_bad_frames)
        return dataclasses.replace(job, source_keys=src, target_keys=tgt, frames=frames, page=frames.page)


@dataclass(frozen=True)
class WriteConfig:
    curves: Literal["bezier", "polyline"] = option("bezier", "cubic Béziers fitted from the Fourier "
                                                             "series, or the sampled polygons")
    tolerance: float = option(0.1, "largest deviation of the Béziers from the retargeted outline, in "
                                   "user units", min=1e-6)
    precision: int = option(3, "decimal places of coordinates", min=0, max=12)
    interpolate: bool = option(False, "tween the animation linearly between frames instead of "
                                      "holding each for 1/fps s")


def output_parts(job: Job, frame: int, curves: list | None = None) -> list[OutPart]:
    """The target parts of one output frame, holes turned back and open paths cut open.

    ``curves`` holds, per target contour, the Bézier control points of every frame
    (F, S, 4); ``None`` writes the sampled polygons.
    """
    parts = []
    c = 0
    for part in job.target_layout:
        contours = []
        for is_closed, flip in zip(part.closed, part.reversed):
            if curves is None:
                z = job.result[frame, c]
                if not is_closed:  # open paths were traced out and back: the first half is the path
                    z = z[: z.shape[0] // 2 + 1]
                elif flip:  # holes run the way they were drawn, so nonzero filling leaves them open
                    z = z[::-1]
            else:
                z = curves[c][frame]
                if not is_closed:
                    z = z[: z.shape[0] // 2]
                elif flip:
                    z = z[::-1, ::-1]
            contours.append(z)
            c += 1
        parts.append(OutPart(part.label, tuple(contours), part.style, part.closed))
    return parts


def capture_digest_of(spec) -> str:
    """Digest of a job's capture: source files and the options of every stage up to the weights."""
    before, _ = split_capture(spec)
    return capture_digest(spec.source.keys, spec.source.frames,
                          settings(before) + [f"parts={spec.source.parts!r}"])


def frame_ids(job: Job) -> tuple[tuple, tuple]:
    """Source numbers and labels of the captured frames (numbered 1.. when a job set none)."""
    numbers = tuple(job.frame_numbers) or tuple(range(1, job.fit.weights.shape[0] + 1))
    labels = tuple(job.frame_labels) or tuple(f"frame {n}" for n in numbers)
    return numbers, labels


def motion_of(job: Job) -> motion.Motion:
    """The captured motion of a job, ready to save."""
    numbers, labels = frame_ids(job)
    keys = tuple(d.label for d in job.source_keys.layers) if job.source_keys else job.key_labels
    return motion.Motion(job.fit, keys, labels, numbers, job.page,
                         job.capture_digest or capture_digest_of(job.spec), job.target_desc.shape[-1]
                         if job.target_desc is not None else job.frame_desc.shape[-1])


def output_frames(job: Job, config: WriteConfig) -> list[list[OutPart]]:
    """Every output frame's parts, as the write stage's options say (Béziers or polygons)."""
    curves = None
    if config.curves == "bezier":
        # one segment count per contour for all frames: every keyframe of an animated d has the
        # same command structure
        curves = []
        for c in range(job.result_desc.shape[1]):
            desc = job.result_desc[:, c]
            curves.append(hermite(desc, segments_for(desc, config.tolerance)))
    return [output_parts(job, i, curves) for i in range(job.result.shape[0])]


class Write:
    """Write the frames, the animation, the layered file and the motion the job asks for."""

    name = "write"
    Config = WriteConfig
    requires = ("result", "result_desc", "page", "target_layout", "fit")
    provides = ("written",)

    def __init__(self, config: WriteConfig):
        self.config = config

    def __call__(self, job: Job) -> Job:
        out = job.spec.output
        prec = self.config.precision
        count = job.result.shape[0]
        numbers, labels = frame_ids(job)
        frames = [with_path_data(parts, prec) for parts in output_frames(job, self.config)]
        planned: list[str] = []
        if out.frames:
            if os.path.exists(out.frames) and not os.path.isdir(out.frames):
                raise InputError(f"output.frames: {out.frames} exists and is not a folder")
            planned += [os.path.join(out.frames, f"frame-{num:04d}.svg") for num in numbers]
        for key in ("animation", "layered", "motion"):
            path = getattr(out, key)
            if path and os.path.isdir(path):
                raise InputError(f"output.{key}: {path} is a folder, expected a file name")
            if path:
                planned.append(path)
        # refuse before writing anything, so a refused run changes nothing
        manifest.check(planned, job.spec.force)
        meta = metadata(__version__, self.digest(job))
        written: list[str] = []
        by_folder: dict[str, dict[str, str]] = {}
        for i, parts in enumerate(frames if out.frames else []):
            self._put(planned[i], frame_svg(job.page, parts, prec, meta), by_folder, written)
            job.tick("write", i + 1, count)
        if out.animation:
            text = animation_svg(job.page, frames, out.fps, prec, self.config.interpolate, meta)
            self._put(out.animation, text, by_folder, written)
        if out.layered:
            self._put(out.layered, layered_svg(job.page, frames, list(labels), prec, meta), by_folder, written)
        if out.motion:
            self._put(out.motion, motion.to_json(motion_of(job)), by_folder, written)
        frames_dir = os.path.abspath(out.frames) if out.frames else None
        for folder, files in by_folder.items():
            manifest.record(folder, files, "frame-" if folder == frames_dir else None)
        return dataclasses.replace(job, written=tuple(written))

    def digest(self, job: Job) -> str:
        """The job digest written into every output's metadata."""
        extra = [f"fps={job.spec.output.fps!r}"]
        return output_digest(job.capture_digest or capture_digest_of(job.spec), job.spec.target.keys,
                             settings(output_steps(job.spec)) + extra)

    @staticmethod
    def _put(path: str, text: str, by_folder: dict, written: list) -> None:
        atomic_write(path, text)
        folder, name = os.path.split(os.path.abspath(path))
        by_folder.setdefault(folder, {})[name] = manifest.digest(text.encode("utf-8"))
        written.append(path)
