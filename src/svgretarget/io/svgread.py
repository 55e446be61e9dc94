"""Reading SVG drawings: layers, groups, transforms, ``<use>``, basic shapes and styles.

Geometry comes out in the root element's user space (every element transform applied; the
viewBox, which only maps user space to the viewport, is kept aside and copied to outputs).
XML is parsed with defusedxml, which refuses entity declarations and external entities.
"""

from __future__ import annotations

import glob as globmod
import os
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .geometry import apply, number, parse_transform, path_to_polylines, shape_to_d

INKSCAPE_NS = "http://www.inkscape.org/namespaces/inkscape"
XLINK_NS = "http://www.w3.org/1999/xlink"

#: Presentation properties kept on parts; all but ``opacity`` inherit (SVG 1.1 appendix N).
STYLE_PROPS = ("fill", "fill-opacity", "fill-rule", "stroke", "stroke-width", "stroke-opacity",
               "stroke-linecap", "stroke-linejoin", "opacity")
_NOT_INHERITED = {"opacity", "display"}
_SKIP = {"defs", "clipPath", "mask", "symbol", "marker", "pattern", "metadata", "title", "desc",
         "style", "script", "linearGradient", "radialGradient", "filter", "text", "image"}
_SHAPES = {"path", "rect", "circle", "ellipse", "line", "polyline", "polygon"}


@dataclass(frozen=True)
class Part:
    """One drawn element: its subpaths as dense polylines in root user space, and its style.

    Attributes
    ----------
    label : str
        ``inkscape:label``, else ``id``, else ``part-<n>`` (1-based document order).
    contours : tuple of complex ndarray, each shape (M,)
    closed : tuple of bool
    style : tuple of (property, value) pairs, resolved with inheritance
    """

    label: str
    contours: tuple
    closed: tuple
    style: tuple = ()


@dataclass(frozen=True)
class Drawing:
    """One key pose or one frame: its label and parts in document (z) order."""

    label: str
    parts: tuple
    source: str = ""
    error: str | None = None  # why the drawing could not be read (tolerant reading only)


@dataclass(frozen=True)
class Page:
    """What an output frame copies from the source frames' root element."""

    width: str | None = None
    height: str | None = None
    viewbox: str | None = None


@dataclass(frozen=True)
class Document:
    path: str
    page: Page
    layers: tuple = field(default_factory=tuple)


def _opacity(text) -> float:
    v = number(text, 1.0)
    return min(max(v, 0.0), 1.0) if np.isfinite(v) else 1.0


def _local(tag: str) -> str:
    return tag.rsplit("}", 1)[-1] if isinstance(tag, str) else ""


def _parse_style(el) -> dict[str, str]:
    props = {}
    for name in STYLE_PROPS + ("display", "visibility"):
        v = el.get(name)
        if v is not None:
            props[name] = v.strip()
    for decl in (el.get("style") or "").split(";"):
        if ":" in decl:
            k, v = decl.split(":", 1)
            k = k.strip()
            if k in STYLE_PROPS or k in ("display", "visibility"):
                props[k] = v.strip()
    return props


def _read(path: str, limit: int = -1) -> bytes:
    """The file's bytes (the first ``limit`` of them), with the errors a user can act on."""
    try:
        with open(path, "rb") as fh:
            data = fh.read(limit)
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise InputError(f"{path}: is a folder, expected an SVG file") from None
    except OSError as exc:
        raise InputError(f"{path}: cannot read: {exc.strerror}") from None
    if not data.strip():
        raise InputError(f"{path}: the file is empty")
    return data


def _xml_error(path: str, exc: Exception) -> InputError:
    """The one-line error for an XML parser's exception."""
    from defusedxml import DefusedXmlException

    if isinstance(exc, DefusedXmlException):
        return InputError(f"{path}: refused unsafe XML ({type(exc).__name__}): entities are not allowed")
    line, col = getattr(exc, "position", (0, 0))
    return InputError(f"{path}:{line}:{col}: malformed XML: {getattr(exc, 'msg', exc)}")


def _parse_xml(path: str):
    import defusedxml.ElementTree as ET
    from defusedxml import DefusedXmlException

    data = _read(path)
    try:
        root = ET.fromstring(data, forbid_dtd=False, forbid_entities=True, forbid_external=True)
    except (DefusedXmlException, ET.ParseError) as exc:
        raise _xml_error(path, exc) from None
    if _local(root.tag) != "svg":
        raise InputError(f"{path}: not an SVG file (root element is <{_local(root.tag)}>)")
    return root


class _Reader:
    def __init__(self, path: str, root, include_hidden: bool, ids: dict | None = None):
        self.path = path
        self.root = root
        self.include_hidden = include_hidden
        self.ids = {el.get("id"): el for el in root.iter() if el.get("id")} if ids is None else ids
        self.missing = None  # raised instead of an error for a <use> of an unseen element

    def label(self, el, default: str) -> str:
        return el.get(f"{{{INKSCAPE_NS}}}label") or el.get("id") or default

    def hidden(self, props: dict) -> bool:
        return props.get("display") == "none" or props.get("visibility") in ("hidden", "collapse")

    def collect(self, el, matrix, style, where: str, out: list, depth: int = 0) -> None:
        """Append the parts under ``el`` (its own transform not yet applied) in document order."""
        if depth > 64:
            raise InputError(f"{self.path}: {where}: elements nested too deep (a <use> cycle?)")
        tag = _local(el.tag)
        if tag in _SKIP:
            return
        props = _parse_style(el)
        if self.hidden(props) and not (self.include_hidden and depth == 0):
            return
        try:
            m = matrix @ parse_transform(el.get("transform"))
        except ValueError as exc:
            raise InputError(f"{self.path}: {where}: {exc}") from None
        merged = {k: v for k, v in style.items() if k not in _NOT_INHERITED}
        op = _opacity(style.get("opacity")) * _opacity(props.get("opacity"))
        merged.update(props)
        if op != 1:
            merged["opacity"] = repr(op)
        else:
            merged.pop("opacity", None)
        if tag == "use":
            ref = el.get(f"{{{XLINK_NS}}}href") or el.get("href") or ""
            target = self.ids.get(ref.lstrip("#"))
            if target is None:
                if self.missing is not None:
                    raise self.missing()
                raise InputError(f"{self.path}: {where}: <use> points to missing element {ref!r}")
            x = number(el.get("x"), 0.0)
            y = number(el.get("y"), 0.0)
            m = m @ np.array([[1, 0, x], [0, 1, y], [0, 0, 1.0]])
            sub = target
            if _local(target.tag) == "symbol":
                for child in target:
                    self.collect(child, m, merged, where, out, depth + 1)
                return
            self.collect(sub, m, merged, where, out, depth + 1)
            return
        if tag in _SHAPES:
            d = el.get("d") if tag == "path" else shape_to_d(tag, el.get)
            if not d:
                return
            label = self.label(el, f"part-{len(out) + 1}")
            try:
                polylines = path_to_polylines(d)
            except InputError as exc:
                raise InputError(f"{self.path}: {where}, part {label!r}: {exc}") from None
            contours, closed = [], []
            for z, is_closed in polylines:
                z = apply(m, z)
                if not np.all(np.isfinite(z)):
                    raise InputError(f"{self.path}: {where}, part {label!r}: NaN or infinite coordinates")
                contours.append(z)
                closed.append(is_closed and tag not in ("line", "polyline"))
            if contours:
                style_items = tuple((k, merged[k]) for k in STYLE_PROPS if k in merged)
                out.append(Part(label, tuple(contours), tuple(closed), style_items))
            return
        for child in el:
            self.collect(child, m, merged, where, out, depth + 1)


def match_labels(reference: list, labels: list) -> list[int]:
    """Indices putting ``labels`` in ``reference``'s order when both hold the same unique labels;
    otherwise document order (the caller has checked the counts)."""
    if len(set(reference)) == len(reference) == len(labels) and set(labels) == set(reference):
        where = {name: i for i, name in enumerate(labels)}
        return [where[name] for name in reference]
    return list(range(len(labels)))


def _is_layer(el) -> bool:
    return _local(el.tag) == "g" and el.get(f"{{{INKSCAPE_NS}}}groupmode") == "layer"


def _page(root) -> Page:
    return Page(root.get("width"), root.get("height"), root.get("viewBox"))


def read_layers(path: str, include_hidden_layers: bool = True, tolerant: bool = False) -> Document:
    """Read an SVG whose layers (or, without layers, top-level groups) are key poses or frames.

    Parameters
    ----------
    path : str
    include_hidden_layers : bool
        Layers hidden in Inkscape are still poses (Inkscape shows one layer at a time); hidden
        elements inside a layer are always skipped.
    tolerant : bool
        Return a layer that cannot be read as a drawing with ``error`` set instead of raising.

    Returns
    -------
    Document
        ``layers`` in document order, each a :class:`Drawing` with at least one part.
    """
    root = _parse_xml(path)
    reader = _Reader(path, root, include_hidden_layers)
    groups = [el for el in root if _is_layer(el)]
    if not groups:
        groups = [el for el in root if _local(el.tag) == "g"]
    if not groups:
        raise InputError(f"{path}: no layers or top-level groups: expected one per pose")
    base = _base(root)
    layers = [_layer(reader, g, i, base, tolerant) for i, g in enumerate(groups, start=1)]
    return Document(path, _page(root), tuple(layers))


def _base(root) -> np.ndarray:
    return parse_transform(root.get("transform")) if root.get("transform") else np.eye(3)


def _layer(reader: "_Reader", g, i: int, base: np.ndarray, tolerant: bool) -> Drawing:
    """One layer (or top-level group) as a drawing; with ``tolerant``, a failure becomes ``error``."""
    label = reader.label(g, f"layer-{i}")
    parts: list[Part] = []
    try:
        reader.collect(g, base, {}, f"layer {label!r}", parts)
        if not parts:
            raise InputError(f"{reader.path}: layer {label!r} has no drawable paths")
    except InputError as exc:
        if not tolerant:
            raise
        return Drawing(label, (), reader.path, str(exc))
    return Drawing(label, tuple(parts), reader.path)


class _NeedsWholeDocument(Exception):
    """A layer uses an element outside itself and <defs>: read the file the ordinary way."""


class FrameSource(Sequence):
    """The source frames, read one at a time: a folder or glob of files, or the layers of one
    file (parsed incrementally, each layer dropped once it has been read), so that a long
    sequence does not have to sit in memory as XML and dense outlines at once.

    ``len()`` is known up front, iteration yields :class:`Drawing` objects in order, and
    ``page`` is the page of the frames. A layer that uses an element of another layer falls back
    to reading the whole file.
    """

    def __init__(self, spec: str, include_hidden_layers: bool = True, tolerant: bool = False):
        self.spec = spec
        self.include_hidden = include_hidden_layers
        self.tolerant = tolerant
        self.files = frame_files(spec)
        if self.files is None:
            root_attrs, self._count, self._layers_mode = _scan(spec)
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

    def __len__(self) -> int:
        return self._count

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[j] for j in range(*i.indices(len(self)))]
        if not -len(self) <= i < len(self):
            raise IndexError(i)
        i %= len(self)
        if self.files is not None:
            return self._file(self.files[i])
        for j, d in enumerate(self):
            if j == i:
                return d
        raise IndexError(i)

    def _file(self, path: str) -> Drawing:
        try:
            return read_drawing(path)[0]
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
            yield from self._stream()
        except _NeedsWholeDocument:
            # restart from the whole document, skipping the frames already given
            done = self._given
            for d in read_layers(self.spec, self.include_hidden, self.tolerant).layers[done:]:
                yield d

    def _stream(self):
        import defusedxml.ElementTree as ET

        self._given = 0
        depth = 0
        root = None
        defs_ids: dict = {}
        index = 0
        base = None
        reader = None
        for event, el in _iterparse(self.spec, ET):
            if event == "start":
                depth += 1
                if depth == 1:
                    root = el
                    base = _base(root)
                    reader = _Reader(self.spec, root, self.include_hidden, ids={})
                    reader.missing = _NeedsWholeDocument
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
            index += 1
            reader.ids = dict(defs_ids)
            reader.ids.update({e.get("id"): e for e in el.iter() if e.get("id")})
            d = _layer(reader, el, index, base, self.tolerant)
            self._given += 1
            yield d
            el.clear()
            root.remove(el)


def _iterparse(path: str, ET):
    """``iterparse`` events of a file, with the same errors as :func:`_parse_xml`."""
    from defusedxml import DefusedXmlException

    try:
        it = ET.iterparse(path, events=("start", "end"), forbid_dtd=False, forbid_entities=True,
                          forbid_external=True)
        for item in it:
            yield item
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    except (DefusedXmlException, ET.ParseError) as exc:
        raise _xml_error(path, exc) from None


def _scan(path: str):
    """Root attributes, the number of frames, and whether layers (not plain groups) are frames.

    Checks the file the way :func:`read_layers` would (parse errors, root element, no frames).
    """
    import defusedxml.ElementTree as ET

    _read(path, 4096)  # exists, is a file, is not empty: checked before any parsing
    depth = 0
    attrs: dict = {}
    layers = groups = 0
    for event, el in _iterparse(path, ET):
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
        if depth == 1:
            root.remove(el)  # keep the scan's memory flat too
    if not (layers or groups):
        raise InputError(f"{path}: no layers or top-level groups: expected one per pose")
    return attrs, (layers or groups), bool(layers)


def read_drawing(path: str) -> tuple[Drawing, Page]:
    """Read a whole SVG file as one drawing (one frame), labelled by its file name."""
    root = _parse_xml(path)
    reader = _Reader(path, root, False)
    parts: list[Part] = []
    label = os.path.splitext(os.path.basename(path))[0]
    for child in root:
        reader.collect(child, np.eye(3), {}, f"file {os.path.basename(path)!r}", parts)
    if not parts:
        raise InputError(f"{path}: no drawable paths")
    return Drawing(label, tuple(parts), path), _page(root)


def frame_files(spec: str) -> list[str] | None:
    """The frame files of a folder or glob, in name order; ``None`` for a single SVG file."""
    if os.path.isdir(spec):
        files = sorted(os.path.join(spec, f) for f in os.listdir(spec) if f.lower().endswith(".svg"))
        if not files:
            raise InputError(f"{spec}: folder has no .svg files")
        return files
    if any(ch in spec for ch in "*?["):
        files = sorted(f for f in globmod.glob(spec) if os.path.isfile(f))
        if not files:
            raise InputError(f"{spec}: no files match this pattern")
        return files
    return None
