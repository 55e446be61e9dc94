"""``trace``: raster frames and keys (images, GIF, video) into outlines, one frame at a time.

It comes after ``load`` (the default pipeline puts it there by itself when the source is raster)
and gives the frames and keys back as drawings of traced parts, so that ``sample`` and the rest
run as on SVG. Vector frames and keys go through unchanged. The frames are traced lazily, as
``sample`` reads them (a batch at a time), so a long clip is never held decoded; the runner's
log counts that time under ``load``. See docs/raster.md.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

from svgretarget.config import option
from svgretarget.io.drawing import DeferredDrawing, Drawing
from svgretarget.io.frames import item_at
from svgretarget.io.raster import RasterFrame, RasterSource, decode_file
from svgretarget.io.tracing import TraceSettings, trace_frame
from svgretarget.pipeline import Job


@dataclass(frozen=True)
class TraceConfig:
    figure: Literal["auto", "background", "alpha", "colour"] = option(
        "auto", "how the figure is found: by distance to the background colour, by alpha, or by its colour",
        more="its colour: the colour or parts option; auto: alpha when the border is transparent, else background")
    background: str | None = option(None, "background colour (#rrggbb); default: the median of the "
                                           "image's border")
    colour: str | None = option(None, "the figure's colour (#rrggbb), with figure: colour")
    tolerance: float = option(0.1, "colour distance (0 to 1, black to white is 1) still counted as the "
                                   "same colour", min=0.0, max=1.0)
    parts: tuple[str, ...] | None = option(None, "several parts by colour, each 'label=#rrggbb' (or "
                                                 "'#rrggbb'): one part per colour")
    keep: Literal["largest", "all"] = option("largest", "which regions of a colour are kept: the "
                                                        "largest, or every one of at least min_area")
    holes: bool = option(True, "trace holes (as inner outlines); false fills them in")
    min_area: float = option(16.0, "pixels: smaller regions and holes are left out", min=0.0)
    smooth: bool = option(True, "a [1, 2, 1] filter on the soft mask before the 0.5 contour",
                          more="edges closer (0.05 to 0.035 px mean on a clean 512 px render), corners rounded "
                               "by about a pixel")

    def settings(self) -> TraceSettings:
        return TraceSettings(self.figure, self.background, self.colour, self.tolerance,
                             tuple(self.parts or ()), self.keep, self.holes, self.min_area, self.smooth)


class _TraceFile:
    """One image file of a folder of frames, decoded and traced when its drawing's parts are
    first asked for (picklable: the path travels, not the pixels)."""

    def __init__(self, path: str, label: str, number: int, settings: TraceSettings):
        self.path, self.label, self.number, self.settings = path, label, number, settings

    def __call__(self) -> tuple:
        frame = RasterFrame(self.label, (), self.path, None, pixels=decode_file(self.path), number=self.number)
        return trace_frame(frame, self.settings).parts


class TracedFrames(Sequence):
    """``frames`` traced one at a time (vector frames go through as they are).

    A folder or glob of images comes as :class:`DeferredDrawing` frames: each file is decoded
    and traced where the frame is used, so with several workers that work is theirs and only
    paths travel. The frames of one file (GIF, video) are decoded in order as they are read and
    traced at once, so that a batch in flight holds outlines, not pixels. A frame that cannot be
    decoded, or has no figure, raises naming it when it is used (the sample stage skips it with
    ``skip_bad_frames``)."""

    def __init__(self, frames, settings: TraceSettings):
        self.frames = frames
        self.settings = settings
        self.spec = getattr(frames, "spec", "")
        self.page = getattr(frames, "page", None)
        self._files = frames.files if isinstance(frames, RasterSource) and frames.kind == "files" else None

    @property
    def left_out(self) -> tuple:
        return getattr(self.frames, "left_out", ())

    def _file(self, i: int) -> Drawing:
        path = self._files[i]
        label = os.path.splitext(os.path.basename(path))[0]
        return DeferredDrawing(label, path, _TraceFile(path, label, i + 1, self.settings))

    def _one(self, frame) -> Drawing:
        return trace_frame(frame, self.settings)  # a vector drawing is given back as it is

    def __len__(self) -> int:
        return len(self.frames)

    def __getitem__(self, i):
        if self._files is not None:
            return item_at(self, i, self._file)
        if isinstance(i, slice):
            return [self._one(f) for f in self.frames[i]]
        return self._one(self.frames[i])

    def __iter__(self):
        if self._files is not None:
            for i in range(len(self._files)):
                yield self._file(i)
            return
        for f in self.frames:
            yield self._one(f)


def _raster(items) -> bool:
    return any(hasattr(d, "pixels") for d in items)


class Trace:
    """Trace raster frames and keys into outlines (sub-pixel contours of a soft mask)."""

    name = "trace"
    Config = TraceConfig
    requires = ("frames", "source_keys")
    provides = ("frames", "source_keys")

    def __init__(self, config: TraceConfig):
        self.config = config

    def __call__(self, job: Job) -> Job:
        s = self.config.settings()
        changes = {}
        frames = job.frames
        if isinstance(frames, RasterSource) or (isinstance(frames, (list, tuple)) and _raster(frames)):
            changes["frames"] = TracedFrames(frames, s)
        keys = job.source_keys
        if keys is not None and _raster(keys.layers):
            changes["source_keys"] = dataclasses.replace(keys, layers=tuple(trace_frame(d, s) for d in keys.layers))
        return dataclasses.replace(job, **changes) if changes else job
