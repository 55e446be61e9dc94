"""The source frames: a folder or glob of SVG files, or the layers of one file read one at a time."""

from __future__ import annotations

import glob as globmod
import os
from collections.abc import Sequence

from ..errors import InputError
from . import leftout
from .drawing import Drawing, Page
from .svgread import _is_layer, _layer, _page, _Reader, read_drawing, read_layers
from .xmlsafe import iterparse as _iterparse_file
from .xmlsafe import local as _local
from .xmlsafe import parse_svg as _parse_xml
from .xmlsafe import read_bytes as _read


class _NeedsWholeDocument(Exception):
    """A layer uses an element outside itself and <defs>: read the file the ordinary way."""


def item_at(seq, i, at):
    """``seq[i]`` for a sequence read by position with ``at(i)``: a slice gives a list, a negative
    index counts from the end, one out of range raises IndexError."""
    if isinstance(i, slice):
        return [at(j) for j in range(*i.indices(len(seq)))]
    if not -len(seq) <= i < len(seq):
        raise IndexError(i)
    return at(i % len(seq))


class FrameSource(Sequence):
    """The source frames, read one at a time: a folder or glob of files, or the layers of one
    file (parsed incrementally, each layer dropped once it has been read), so that a long
    sequence does not have to sit in memory as XML and dense outlines at once.

    ``len()`` is known up front, iteration yields :class:`Drawing` objects in order, and
    ``page`` is the page of the frames. A layer that uses an element of another layer falls back
    to reading the whole file. ``left_out`` is what the frames read so far left out.

    The parts are :class:`~.drawing.DeferredPart`: reading walks the XML only, and each part's
    path data is sampled when its contours are first used, so with several workers the sampling
    (most of the reading's cost) is done in them. A path data error then surfaces there, with
    the same message.
    """

    def __init__(self, spec: str, include_hidden_layers: bool = True, tolerant: bool = False):
        self.spec = spec
        self.include_hidden = include_hidden_layers
        self.tolerant = tolerant
        self.files = frame_files(spec)
        self._left: dict = {}
        if self.files is None and spec.lower().endswith(".json"):
            self._drawn = lottie_frames(spec)  # kept: the files live as long as this source
            self.files = self._drawn.files
        if self.files is None:
            root_attrs, self._count, self._layers_mode, self._styles = _scan(spec)
            self.page = Page(root_attrs.get("width"), root_attrs.get("height"), root_attrs.get("viewBox"))
        else:
            self._count = len(self.files)
            self.page = None
            for f in self.files:
                try:
                    self.page = _page(_parse_xml(f))
                    break
                except InputError:
                    if not tolerant:
                        raise
            if self.page is None:
                raise InputError(f"{spec}: no frame could be read")

    @property
    def left_out(self) -> tuple:
        return leftout.merge(*self._left.values())

    def _note(self, d: Drawing) -> Drawing:
        self._left[(d.source, d.label)] = d.left_out
        return d

    def __len__(self) -> int:
        return self._count

    def __getitem__(self, i):
        return item_at(self, i, self._at)

    def _at(self, i: int) -> Drawing:
        if self.files is not None:
            return self._file(self.files[i])
        for j, d in enumerate(self):
            if j == i:
                return d
        raise IndexError(i)

    def _file(self, path: str) -> Drawing:
        try:
            return self._note(read_drawing(path, deferred=True)[0])
        except InputError as exc:
            if not self.tolerant:
                raise
            return Drawing(os.path.splitext(os.path.basename(path))[0], (), path, str(exc))

    def __iter__(self):
        if self.files is not None:
            for f in self.files:
                yield self._file(f)
            return
        try:
            for d in self._stream():
                yield self._note(d)
        except _NeedsWholeDocument:
            # restart from the whole document, skipping the frames already given
            done = self._given
            for d in read_layers(self.spec, self.include_hidden, self.tolerant, deferred=True).layers[done:]:
                yield self._note(d)

    def _stream(self):
        self._given = 0
        depth = 0
        root = None
        defs_ids: dict = {}
        index = 0
        reader = None
        for event, el in _iterparse_file(self.spec):
            if event == "start":
                depth += 1
                if depth == 1:
                    root = el
                continue
            depth -= 1
            if depth != 1:
                continue
            # a child of the root has been read whole
            tag = _local(el.tag)
            counts = _is_layer(el) if self._layers_mode else tag == "g"
            if not counts:
                defs_ids.update({e.get("id"): e for e in el.iter() if e.get("id")})
                continue
            if reader is None:
                reader = _Reader(self.spec, root, self.include_hidden, ids={}, styles=self._styles)
                reader.missing = _NeedsWholeDocument
                reader.deferred = True  # path data is sampled where the frame is used
                if reader.sheet is not None and reader.sheet.structural:
                    raise _NeedsWholeDocument()
            index += 1
            reader.ids = dict(defs_ids)
            reader.ids.update({e.get("id"): e for e in el.iter() if e.get("id")})
            reader.match_css()
            d = _layer(reader, el, index, self.tolerant)
            self._given += 1
            yield d
            el.clear()
            root.remove(el)


def _scan(path: str):
    """Root attributes, the number of frames, whether layers (not plain groups) are frames, and
    the text of the style sheets.

    Checks the file the way :func:`read_layers` would (parse errors, root element, no frames).
    """
    from .css import style_texts

    _read(path, 4096)  # exists, is a file, is not empty: checked before any parsing
    depth = 0
    attrs: dict = {}
    layers = groups = 0
    styles: list = []
    for event, el in _iterparse_file(path):
        if event == "start":
            depth += 1
            if depth == 1:
                if _local(el.tag) != "svg":
                    raise InputError(f"{path}: not an SVG file (root element is <{_local(el.tag)}>)")
                attrs = dict(el.attrib)
                root = el
            elif depth == 2:
                layers += _is_layer(el)
                groups += _local(el.tag) == "g"
            continue
        depth -= 1
        if _local(el.tag) == "style":
            styles.extend(style_texts(el))
        if depth == 1:
            root.remove(el)  # keep the scan's memory flat too
    if not (layers or groups):
        raise InputError(f"{path}: no layers or top-level groups: expected one per pose")
    return attrs, (layers or groups), bool(layers), styles


#: File names a folder of frames takes (``.svgz``: gzip-compressed SVG).
FRAME_SUFFIXES = (".svg", ".svgz")


def frame_files(spec: str) -> list[str] | None:
    """The frame files of a folder or glob, in name order; ``None`` for a single file.

    A folder's SVG files, or when it has none its images (raster frames, see :mod:`.raster`)."""
    from .raster import IMAGE_SUFFIXES

    if os.path.isdir(spec):
        names = sorted(os.listdir(spec))
        files = [os.path.join(spec, f) for f in names if f.lower().endswith(FRAME_SUFFIXES)] or \
            [os.path.join(spec, f) for f in names if f.lower().endswith(IMAGE_SUFFIXES)]
        if not files:
            raise InputError(f"{spec}: folder has no .svg, .svgz or image (.png, .jpg, ...) files")
        return files
    if any(ch in spec for ch in "*?["):
        files = sorted(f for f in globmod.glob(spec) if os.path.isfile(f))
        if not files:
            raise InputError(f"{spec}: no files match this pattern")
        return files
    return None


#: How late (in frames) a Lottie frame is drawn: just past its own time, so that hold keyframes
#: are drawn as players draw them (and an eased key moves by a thousandth of a frame).
NUDGE = 1e-3


class LottieFrames:
    """A Lottie animation (JSON) drawn at each of its frames into SVG files of a temporary
    folder, removed with this object: frame k (from 0) is the animation at time ``ip + k``,
    drawn by the ``lottie`` package's SVG exporter. ``files`` in order.

    Each frame is drawn a thousandth of a frame late (:data:`NUDGE`): exactly at a hold
    keyframe the package still draws the keyframe before (lottie-web, the reference player,
    draws the new one)."""

    def __init__(self, path: str):
        import tempfile

        try:
            from lottie.exporters.svg import export_svg
            from lottie.importers.core import import_lottie
        except ImportError:
            raise InputError(f"{path}: reading Lottie frames needs the lottie package (pip install 'lottie>=0.7,<0.8')") from None
        try:
            anim = import_lottie(path)
        except OSError as exc:
            raise InputError(f"{path}: cannot read: {exc.strerror}") from None
        except Exception as exc:  # the importer's own errors: not JSON, not Lottie
            raise InputError(f"{path}: not a Lottie animation ({type(exc).__name__}: {exc})") from None
        count = int(round((anim.out_point or 0) - (anim.in_point or 0)))
        if count < 1:
            raise InputError(f"{path}: the Lottie animation has no frames (ip {anim.in_point}, op {anim.out_point})")
        self._dir = tempfile.TemporaryDirectory(prefix="svgretarget-lottie-")
        self.files = []
        for k in range(count):
            file = os.path.join(self._dir.name, f"frame-{k + 1:04d}.svg")
            with open(file, "w", encoding="utf-8") as fh:
                export_svg(anim, fh, frame=anim.in_point + k + NUDGE)
            self.files.append(file)


def lottie_frames(path: str) -> LottieFrames:
    """The frames of a Lottie animation as SVG files (see :class:`LottieFrames`)."""
    if not os.path.isfile(path):
        raise InputError(f"{path}: no such file")
    return LottieFrames(path)


def open_frames(spec: str, include_hidden_layers: bool = True, tolerant: bool = False):
    """The frames of any frames input: a :class:`FrameSource` of SVG, or a
    :class:`~svgretarget.io.raster.RasterSource` of images or video (frames to be traced)."""
    from .raster import RasterSource, is_raster

    if is_raster(spec):
        return RasterSource(spec, tolerant)
    return FrameSource(spec, include_hidden_layers, tolerant)
