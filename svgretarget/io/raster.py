"""Raster source frames: a folder or glob of images, an animated GIF (or other multi-frame image),
or a video, decoded one frame at a time.

A raster frame is a :class:`RasterFrame`: a :class:`Drawing` with no parts yet and its pixels
(``uint8``, ``(H, W, 3)`` or ``(H, W, 4)``); the ``trace`` stage turns it into outlines. One pixel
is one user unit and the origin is the image's top-left corner, on pixel edges (as when an SVG of
the image's size is drawn), so the page is ``width=W height=H viewBox="0 0 W H"``.

The decoders (Pillow; imageio-ffmpeg for video) are the ``raster`` extra; without them, a raster
input is a one-line error saying how to install it.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from ..errors import InputError
from .drawing import Drawing, Page
from .frames import item_at

#: Still images a folder or glob of frames may hold (read by Pillow).
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp", ".ppm", ".pgm", ".pbm", ".tga")
#: Single files that are a clip of frames: multi-frame images (Pillow) ...
CLIP_SUFFIXES = (".gif", ".apng")
#: ... and videos (imageio-ffmpeg).
VIDEO_SUFFIXES = (".mp4", ".webm", ".mov", ".mkv", ".avi", ".m4v")

INSTALL = "pip install 'svgretarget[raster]'"


def need(module: str):
    """Import one of the raster extra's modules, or raise a one-line :class:`InputError`."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        raise InputError(f"raster frames need the 'raster' extra (no module {module.split('.')[0]!r}): "
                         f"{INSTALL}") from None


@dataclass(frozen=True)
class RasterFrame(Drawing):
    """A decoded frame, not traced yet (``pixels`` is ``None`` when ``error`` says why)."""

    pixels: Any = None
    number: int = 0  # 1-based in its clip
    clip: bool = False  # one of the frames of one file (GIF, video), not a file of its own

    @property
    def where(self) -> str:
        """The frame, for messages: its file, or the clip and its number."""
        return f"{self.source}: frame {self.number}" if self.clip else self.source


def _suffix(path: str) -> str:
    return os.path.splitext(path)[1].lower()


def is_image(path: str) -> bool:
    return _suffix(path) in IMAGE_SUFFIXES + CLIP_SUFFIXES


def is_raster(spec: str) -> bool:
    """Whether a frames (or keys) input is raster: an image or video file, or a folder or glob
    of images (a folder with SVG files in it is vector)."""
    if not isinstance(spec, str):
        return False
    if os.path.isdir(spec) or any(ch in spec for ch in "*?["):
        from .frames import frame_files

        try:
            files = frame_files(spec)
        except InputError:
            return False
        return bool(files) and all(is_image(f) for f in files)
    return _suffix(spec) in IMAGE_SUFFIXES + CLIP_SUFFIXES + VIDEO_SUFFIXES


def page_of(width: int, height: int) -> Page:
    return Page(str(width), str(height), f"0 0 {width} {height}")


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return text[0] if text else type(exc).__name__


def _pixels(im):
    """An image's pixels as ``uint8`` RGB, or RGBA when it has transparency."""
    import numpy as np

    has_alpha = im.mode in ("RGBA", "LA", "PA") or "transparency" in im.info
    return np.asarray(im.convert("RGBA" if has_alpha else "RGB"))


def decode_file(path: str):
    """The pixels of one image file (uint8, (H, W, 3) or (H, W, 4)), or :class:`InputError` naming it."""
    Image = need("PIL.Image")
    try:
        with Image.open(path) as im:
            return _pixels(im)
    except Exception as exc:
        raise InputError(f"{path}: cannot decode: {_one_line(exc)}") from None


class RasterSource(Sequence):
    """Raster frames, decoded one at a time as they are asked for: ``len()`` is known up front,
    iteration yields :class:`RasterFrame` objects in order, ``page`` is the image size.

    ``tolerant``: a frame that cannot be decoded comes back with ``error`` set instead of raising.
    """

    def __init__(self, spec: str, tolerant: bool = False):
        self.spec = spec
        self.tolerant = tolerant
        self.left_out = ()
        if os.path.isdir(spec) or any(ch in spec for ch in "*?["):
            from .frames import frame_files

            self.kind, self.files = "files", frame_files(spec)
        elif not os.path.exists(spec):
            raise InputError(f"{spec}: no such file")
        elif _suffix(spec) in VIDEO_SUFFIXES:
            self.kind, self.files = "video", None
        else:
            self.kind, self.files = "clip", None
        if self.kind == "video":
            ffmpeg = need("imageio_ffmpeg")
            try:
                self._count = int(ffmpeg.count_frames_and_secs(spec)[0])
                gen = ffmpeg.read_frames(spec, pix_fmt="rgb24")
                meta = next(gen)
                gen.close()
            except Exception as exc:
                raise InputError(f"{spec}: cannot decode the video: {_one_line(exc)}") from None
            w, h = meta["size"]
            self.size = (int(w), int(h))
            if not self._count:
                raise InputError(f"{spec}: the video has no frames")
        elif self.kind == "clip":
            Image = need("PIL.Image")
            try:
                with Image.open(spec) as im:
                    self._count = int(getattr(im, "n_frames", 1))
                    self.size = im.size
            except Exception as exc:
                raise InputError(f"{spec}: cannot decode the image: {_one_line(exc)}") from None
        else:
            need("PIL.Image")
            self._count = len(self.files)
            self.size = None
            for i in range(self._count):
                f = self[i]
                if f.error is None:
                    self.size = (f.pixels.shape[1], f.pixels.shape[0])
                    break
                if not tolerant:
                    raise InputError(f.error)
            if self.size is None:
                raise InputError(f"{spec}: no frame could be read")
        self.page = page_of(*self.size)

    def __len__(self) -> int:
        return self._count

    def _label(self, i: int) -> str:
        if self.files is not None:
            return os.path.splitext(os.path.basename(self.files[i]))[0]
        return f"frame {i + 1}"

    def _source(self, i: int) -> str:
        return self.files[i] if self.files is not None else self.spec

    def _bad(self, i: int, why: str) -> RasterFrame:
        msg = f"{self._source(i)}: frame {i + 1}: cannot decode: {why}" if self.files is None else \
            f"{self.files[i]}: cannot decode: {why}"
        if not self.tolerant:
            raise InputError(msg)
        return RasterFrame(self._label(i), (), self._source(i), msg, number=i + 1, clip=self.files is None)

    def _frame(self, i: int, pixels) -> RasterFrame:
        return RasterFrame(self._label(i), (), self._source(i), None, pixels=pixels, number=i + 1,
                           clip=self.files is None)

    def __getitem__(self, i):
        return item_at(self, i, self._at)

    def _at(self, i: int):
        if self.kind == "files":
            try:
                return self._frame(i, decode_file(self.files[i]))
            except InputError as exc:
                if not self.tolerant:
                    raise
                return RasterFrame(self._label(i), (), self.files[i], str(exc), number=i + 1)
        return self.pick([i])[0]

    def pick(self, indices) -> list:
        """The frames at these 0-based indices, in that order, decoded in one pass."""
        want = sorted(set(indices))
        got: dict = {}
        it = iter(self)
        for j, f in enumerate(it):
            if j in want:
                got[j] = f
            if len(got) == len(want):
                break
        close = getattr(it, "close", None)
        if close:
            close()
        return [got[i] for i in indices]

    def __iter__(self):
        if self.kind == "files":
            for i in range(len(self)):
                yield self[i]
        elif self.kind == "clip":
            yield from self._clip()
        else:
            yield from self._video()

    def _clip(self):
        Image = need("PIL.Image")
        try:
            im = Image.open(self.spec)
        except Exception as exc:
            for i in range(len(self)):
                yield self._bad(i, _one_line(exc))
            return
        with im:
            for i in range(len(self)):
                try:
                    im.seek(i)
                    px = _pixels(im)
                except Exception as exc:
                    yield self._bad(i, _one_line(exc))
                    continue
                yield self._frame(i, px)

    def _video(self):
        import numpy as np

        ffmpeg = need("imageio_ffmpeg")
        w, h = self.size
        i = 0
        gen = ffmpeg.read_frames(self.spec, pix_fmt="rgb24")
        try:
            next(gen)  # the meta data
            for data in gen:
                if i >= len(self):
                    break
                yield self._frame(i, np.frombuffer(data, np.uint8).reshape(h, w, 3))
                i += 1
        except InputError:
            raise
        except Exception as exc:
            why = _one_line(exc)
            while i < len(self):
                yield self._bad(i, why)
                i += 1
        finally:
            gen.close()
        while i < len(self):  # fewer frames than counted
            yield self._bad(i, "the clip ends early")
            i += 1
