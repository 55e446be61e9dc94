"""``load``: reads the three inputs (source keys, source frames, target keys); raster frames and
keys are decoded here, one frame at a time, and traced by the ``trace`` stage."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from svgretarget.config import KeyFrames, option
from svgretarget.errors import InputError
from svgretarget.io import svgread
from svgretarget.io.frames import open_frames
from svgretarget.io.labels import count_mismatch
from svgretarget.io.raster import RasterSource, is_raster
from svgretarget.pipeline import Job


@dataclass(frozen=True)
class LoadConfig:
    include_hidden_layers: bool = option(True, "count layers hidden in Inkscape as poses (elements "
                                               "hidden inside a layer are always skipped)")


def _pair_keys(sl: list[str], where: str, tgt: svgread.Document, listed: bool = False,
               motion: bool = False) -> svgread.Document:
    """Target keys in the source keys' order (``sl``, their labels, from ``where``): by label
    when both label them alike, else by order (``listed``, ``motion``: see
    :func:`~svgretarget.io.labels.count_mismatch`)."""
    if len(sl) != len(tgt.layers):
        raise InputError(count_mismatch(sl, where, [d.label for d in tgt.layers], tgt.path, listed, motion))
    order = svgread.match_labels(sl, [d.label for d in tgt.layers])
    return dataclasses.replace(tgt, layers=tuple(tgt.layers[i] for i in order))


class Load:
    """Read source keys, source frames (layered file, folder or glob; or images, GIF, video) and target keys."""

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
            return dataclasses.replace(job, target_keys=_pair_keys(list(job.key_labels), job.motion_file, tgt,
                                                                   motion=True))
        # frames are read one at a time as the sample stage asks for them; raster ones (images,
        # GIF, video) are decoded one at a time too, and traced by the trace stage
        frames = open_frames(spec.source.frames, hidden, tolerant=spec.skip_bad_frames)
        src = _source_keys(spec.source.keys, frames, hidden)
        listed = isinstance(spec.source.keys, KeyFrames)
        where = f"source.keys.frames ({src.path})" if listed else src.path
        tgt = _pair_keys([d.label for d in src.layers], where, tgt, listed)
        return dataclasses.replace(job, source_keys=src, target_keys=tgt, frames=frames, page=frames.page)


def _source_keys(keys, frames, hidden: bool) -> svgread.Document:
    """The source keys: an SVG of layers, raster images (a folder, glob or GIF; traced later), or
    frames of the clip (``KeyFrames``, 1-based numbers)."""
    if isinstance(keys, KeyFrames):
        bad = [n for n in keys.frames if not 1 <= n <= len(frames)]
        if bad:
            raise InputError(f"source.keys.frames: frame {bad[0]} is not in {frames.spec} "
                             f"(it has frames 1 to {len(frames)})")
        if not keys.frames:
            raise InputError("source.keys.frames: give at least one frame number")
        picked = frames.pick([n - 1 for n in keys.frames]) if hasattr(frames, "pick") else \
            [frames[n - 1] for n in keys.frames]
        for d in picked:
            if d.error:
                raise InputError(f"source.keys.frames: {d.error}")
        return svgread.Document(frames.spec, frames.page, tuple(picked))
    if is_raster(keys):
        images = RasterSource(keys)
        return svgread.Document(keys, images.page, tuple(images))
    return svgread.read_layers(keys, hidden)
