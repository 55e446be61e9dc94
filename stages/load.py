"""``load``: reads the three SVG inputs (source keys, source frames, target keys)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from svgretarget.config import option
from svgretarget.errors import InputError
from svgretarget.io import svgread
from svgretarget.pipeline import Job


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
