"""Reading SVG drawings: layers, groups, transforms, ``<use>``, viewports, basic shapes and styles.

Geometry comes out in the root element's user space (every element transform applied, the
root's own ``transform`` too; the root's viewBox, which only maps user space to the viewport, is
kept aside and copied to outputs). Styles cascade as in CSS: presentation attributes, then
``<style>`` rules (see :mod:`.css`), then the ``style`` attribute, ``!important`` over all;
inherited from the root ``<svg>`` down. Lengths take CSS units and percentages (see
:mod:`.units`). XML is parsed with defusedxml, plain or gzip-compressed (see :mod:`.xmlsafe`).

Text, images, clip paths, masks, markers and filters are left out, and so are a ``<use>`` of a
missing element and a shape with neither fill nor stroke; each drawing records what it left out
(see :mod:`.leftout`).

The frame sources are in :mod:`.frames`, label matching in :mod:`.labels`, the value types in
:mod:`.drawing` (all still importable from here).
"""

from __future__ import annotations

import math
import os
import re

import numpy as np

from ..errors import InputError
from . import leftout
from .drawing import DeferredPart, Document, Drawing, Page, Part
from .geometry import apply, number, parse_transform, path_to_polylines, shape_to_d
from .units import AXIS, is_plain, length
from .viewport import translate, viewbox, viewbox_matrix
from .xmlsafe import local as _local
from .xmlsafe import parse_svg as _parse_xml

INKSCAPE_NS = "http://www.inkscape.org/namespaces/inkscape"
XLINK_NS = "http://www.w3.org/1999/xlink"

#: Presentation properties kept on parts; all but ``opacity`` inherit (SVG 1.1 appendix N).
STYLE_PROPS = ("fill", "fill-opacity", "fill-rule", "stroke", "stroke-width", "stroke-opacity",
               "stroke-linecap", "stroke-linejoin", "opacity")
_MARKERS = ("marker-start", "marker-mid", "marker-end")
#: Every property the reader follows: those kept, and those that decide what is drawn or left out.
_TRACKED = STYLE_PROPS + ("display", "visibility", "clip-path", "mask", "filter", "marker") + _MARKERS
_TRACKED_SET = frozenset(_TRACKED)
_NOT_INHERITED = {"opacity", "display", "clip-path", "mask", "filter"}
_SKIP = {"defs", "clipPath", "mask", "symbol", "marker", "pattern", "metadata", "title", "desc",
         "style", "script", "linearGradient", "radialGradient", "filter", "foreignObject", "font",
         "font-face", "cursor", "view"}
#: Elements left out whole, by kind (``flowRoot`` is Inkscape's flowed text, regions included).
_LEFT_OUT = {"text": "text", "flowRoot": "text", "image": "image"}
_SHAPES = {"path", "rect", "circle", "ellipse", "line", "polyline", "polygon"}
_MARKABLE = {"path", "line", "polyline", "polygon"}
#: The children a ``<switch>`` chooses from (SVG 1.1 section 5.8.2).
_SWITCHABLE = _SHAPES | {"g", "use", "svg", "switch", "a", "text", "image", "foreignObject", "flowRoot"}
#: Languages a ``systemLanguage`` test passes for (fixed, so the same file always reads the same).
LANGUAGES = ("en",)
_IMPORTANT = re.compile(r"\s*!\s*important\s*$", re.IGNORECASE)
_URL = re.compile(r"url\(\s*['\"]?\s*([^'\")]*?)\s*['\"]?\s*\)")
_HIDDEN = ("hidden", "collapse")

def _opacity(text) -> float:
    v = number(text, 1.0)
    return min(max(v, 0.0), 1.0) if np.isfinite(v) else 1.0

def _inherit(style: dict, props: dict) -> dict:
    """The style an element's children inherit: the parent's inherited properties, the element's
    own over them (``inherit`` takes the parent's), and the product of the opacities."""
    merged = {k: v for k, v in style.items() if k not in _NOT_INHERITED}
    op = _opacity(style.get("opacity")) * _opacity(props.get("opacity"))
    for k, v in props.items():
        if v == "inherit":
            if k in style:
                merged[k] = style[k]
            else:
                merged.pop(k, None)
        else:
            merged[k] = v
    if op != 1:
        merged["opacity"] = repr(op)
    else:
        merged.pop("opacity", None)
    return merged


def _fmt(v: float) -> str:
    return f"{v:.6g}"


def _scale(m: np.ndarray) -> float:
    """How much a transform scales lengths: sqrt(|det|) of its linear part (1 within 1e-9)."""
    s = math.sqrt(abs(m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0]))
    return 1.0 if abs(s - 1.0) < 1e-9 else s


class _Reader:
    """Walks one document's tree into parts, recording what it leaves out.

    ``ids`` maps ids to elements for ``<use>``; ``missing``, when set, is raised instead of
    skipping a ``<use>`` of an element not (yet) seen; ``css`` maps elements to the declarations of
    the style sheet that select them (see :class:`.css.Stylesheet`).
    """

    def __init__(self, path: str, root, include_hidden: bool, ids: dict | None = None, styles=None):
        self.path = path
        self.root = root
        self.include_hidden = include_hidden
        self.guides = 0  # guide sublayers skipped in the current layer
        if ids is None:
            ids, found = {}, []
            for el in root.iter():
                i = el.get("id")
                if i:
                    ids[i] = el
                if el.tag == "{http://www.w3.org/2000/svg}style" or el.tag == "style":
                    found.append(el)
            if found and styles is None:
                from .css import style_texts

                styles = [t for el in found for t in style_texts(el)]
        self.ids = ids
        self.missing = None  # raised instead of skipping a <use> of an unseen element
        self.sheet = None
        if styles:
            from .css import Stylesheet

            self.sheet = Stylesheet(styles) or None
        self.css: dict = {}
        self.match_css()
        self.left: list = []
        self._seen: set = set()
        self._context = None
        self._polylines: dict = {}
        #: parts as :class:`DeferredPart`: path data sampled where the drawing is used
        self.deferred = False

    def match_css(self) -> None:
        """Match the style sheet against the tree as it is now (streaming reads call it per layer)."""
        if self.sheet is not None:
            self.css = self.sheet.match(self.root)

    def label(self, el, default: str) -> str:
        return el.get(f"{{{INKSCAPE_NS}}}label") or el.get("id") or default

    # -- the cascade ------------------------------------------------------------------------------

    def declared(self, el) -> dict:
        """The element's own property values: presentation attributes, then style sheet rules,
        then its ``style`` attribute; ``!important`` declarations over all of them."""
        get = el.get
        props = {name: v.strip() for name, v in el.attrib.items() if name in _TRACKED_SET}
        important = {}
        for name, value, imp in self.css.get(el, ()):
            if name in _TRACKED_SET:
                (important if imp else props)[name] = value
        for decl in (get("style") or "").split(";"):
            if ":" in decl:
                k, v = decl.split(":", 1)
                k = k.strip()
                if k in _TRACKED_SET:
                    v = v.strip()
                    hit = _IMPORTANT.search(v)
                    if hit:
                        important[k] = v[: hit.start()].rstrip()
                    else:
                        props[k] = v
        if important:
            props.update(important)
        if "marker" in props:  # the shorthand: longhands given too win
            v = props.pop("marker")
            for k in _MARKERS:
                props.setdefault(k, v)
        return props

    def context(self):
        """``(matrix, style, viewport)`` under the root ``<svg>``: its transform (SVG 2), the
        style its children inherit, and the size percentages are of."""
        if self._context is None:
            root = self.root
            props = self.declared(root)
            props.pop("display", None)
            try:
                m = parse_transform(root.get("transform"))
            except ValueError as exc:
                raise InputError(f"{self.path}: root <svg>: {exc}") from None
            vb = viewbox(root.get("viewBox"))
            if vb:
                vp = (vb[2], vb[3])
            else:
                w, h = length(root.get("width"), 0.0), length(root.get("height"), 0.0)
                vp = (w if w > 0 else 100.0, h if h > 0 else 100.0)
            self._root_props = props
            self._context = (m, _inherit({}, props), vp)
        return self._context

    # -- what is left out -------------------------------------------------------------------------

    def start(self) -> None:
        """Begin a new drawing's record of what was left out (with the root's own effects)."""
        self.left, self._seen = [], set()
        self._polylines = {}  # per drawing: a long streamed file keeps flat memory
        self.context()
        self.effects(self._root_props)

    def leave(self, kind: str, el=None, name: str = "") -> None:
        if el is not None:
            eid = el.get("id")
            key, name = ((kind, "#" + eid), "#" + eid) if eid else ((kind, id(el)), "")
        else:
            key = (kind, name)
        if key not in self._seen:
            self._seen.add(key)
            self.left.append((kind, name))

    def refer(self, kind: str, value) -> None:
        if value and value != "none":
            hit = _URL.search(value)
            self.leave(kind, name=(("#" + hit.group(1).lstrip("#")) if hit and hit.group(1) else value))

    def effects(self, props: dict) -> None:
        for kind in ("clip-path", "mask", "filter"):
            self.refer(kind, props.get(kind))

    # -- the tree ---------------------------------------------------------------------------------

    def passes(self, el) -> bool:
        """Conditional processing (SVG 1.1 section 5.8): no extension is supported, every
        feature is (as in SVG 2), and the languages are :data:`LANGUAGES`."""
        get = el.get
        ext = get("requiredExtensions")
        if ext is not None:
            return False
        feat = get("requiredFeatures")
        if feat is not None and not feat.strip():
            return False
        lang = get("systemLanguage")
        if lang is not None:
            tags = [t.strip().lower() for t in lang.split(",")]
            return any(t == u or t.startswith(u + "-") for t in tags for u in LANGUAGES)
        return True

    def collect(self, el, matrix, style, where: str, out: list, depth: int = 0, vp=None,
                size=None) -> None:
        """Append the parts under ``el`` (its own transform not yet applied) in document order.

        ``vp`` is the nearest viewport's size; ``size`` the width and height a ``<use>`` gives
        the ``<svg>`` it refers to.
        """
        if depth > 64:
            raise InputError(f"{self.path}: {where}: elements nested too deep (a <use> cycle?)")
        tag = _local(el.tag)
        if tag in _SKIP or not self.passes(el):
            return
        if depth > 0 and _is_guide(el):
            self.guides += 1  # the source pose the artist drew over, not part of the drawing
            return
        props = self.declared(el)
        if self.include_hidden and depth == 0:  # a hidden layer is still a pose
            props.pop("display", None)
            props.pop("visibility", None)
        elif props.get("display") == "none":
            return
        if vp is None:
            vp = self.context()[2]
        try:
            m = matrix @ parse_transform(el.get("transform"))
        except ValueError as exc:
            raise InputError(f"{self.path}: {where}: {exc}") from None
        merged = _inherit(style, props)
        if tag in _LEFT_OUT:
            if merged.get("visibility") not in _HIDDEN:
                self.leave(_LEFT_OUT[tag], el)
            return
        self.effects(props)
        if tag in _SHAPES:
            self.shape(el, tag, m, merged, where, out, vp)
        elif tag == "use":
            self.use(el, m, merged, where, out, depth, vp)
        elif tag == "svg":
            self.viewport(el, m, merged, where, out, depth, vp, size)
        elif tag == "switch":
            for child in el:
                if _local(child.tag) in _SWITCHABLE and self.passes(child):
                    self.collect(child, m, merged, where, out, depth + 1, vp)
                    break
        else:
            for child in el:
                self.collect(child, m, merged, where, out, depth + 1, vp)

    def use(self, el, m, style, where, out, depth, vp) -> None:
        """``<use>`` (SVG 1.1 section 5.6): the element referred to, moved by x and y; a
        ``<symbol>`` or ``<svg>`` gets the use's width and height as its viewport."""
        ref = el.get(f"{{{XLINK_NS}}}href") or el.get("href") or ""
        target = self.ids.get(ref.strip().lstrip("#")) if ref.strip().startswith("#") else None
        if target is None:
            if self.missing is not None:
                raise self.missing()
            uid = el.get("id")
            self.leave("use", name=(f"#{uid} to " if uid else "to ") + (ref.strip() or "nothing"))
            return
        m = m @ translate(length(el.get("x"), 0.0, vp, "x"), length(el.get("y"), 0.0, vp, "y"))
        kind = _local(target.tag)
        if kind == "symbol":
            self.symbol(target, el, m, style, where, out, depth, vp)
        elif kind == "svg":
            self.collect(target, m, style, where, out, depth + 1, vp, size=(el.get("width"), el.get("height")))
        else:
            self.collect(target, m, style, where, out, depth + 1, vp)

    def symbol(self, sym, use, m, style, where, out, depth, vp) -> None:
        """A ``<symbol>`` drawn by a ``<use>``: its viewBox fitted to the use's width and height
        (100% of the viewport when missing)."""
        if not self.passes(sym):
            return
        props = self.declared(sym)
        props.pop("display", None)
        merged = _inherit(style, props)
        self.effects(props)
        vb = viewbox(sym.get("viewBox"))
        w = length(use.get("width") or "100%", 0.0, vp, "x")
        h = length(use.get("height") or "100%", 0.0, vp, "y")
        if vb:
            if w <= 0 or h <= 0:
                return
            m = m @ viewbox_matrix(vb, sym.get("preserveAspectRatio"), w, h)
            vp = (vb[2], vb[3])
        elif w > 0 and h > 0:
            vp = (w, h)
        for child in sym:
            self.collect(child, m, merged, where, out, depth + 1, vp)

    def viewport(self, el, m, style, where, out, depth, vp, size=None) -> None:
        """A nested ``<svg>`` (SVG 1.1 section 7.9): a new viewport at x, y of width by height,
        with its viewBox fitted into it. Its clipping to the viewport is not applied."""
        w_text, h_text = size if size is not None else (None, None)
        w = length(w_text or el.get("width") or "100%", 0.0, vp, "x")
        h = length(h_text or el.get("height") or "100%", 0.0, vp, "y")
        if w <= 0 or h <= 0:
            return
        m = m @ translate(length(el.get("x"), 0.0, vp, "x"), length(el.get("y"), 0.0, vp, "y"))
        vb = viewbox(el.get("viewBox"))
        if vb:
            m = m @ viewbox_matrix(vb, el.get("preserveAspectRatio"), w, h)
            vp = (vb[2], vb[3])
        else:
            vp = (w, h)
        for child in el:
            self.collect(child, m, style, where, out, depth + 1, vp)

    def shape(self, el, tag, m, style, where, out, vp) -> None:
        """A path or basic shape, as one part (nothing when it is invisible or draws nothing)."""
        if style.get("visibility") in _HIDDEN:
            return
        if _unpainted(style):  # drawn with neither fill nor stroke: nothing shows
            self.leave("invisible", el)
            return
        if tag == "path":
            d = el.get("d")
        else:
            def get(k, _get=el.get):
                v = _get(k)
                if v is None or k == "points" or is_plain(v):
                    return v
                v = length(v, None, vp, AXIS.get(k, ""))
                return None if v is None else repr(v)

            d = shape_to_d(tag, get)
        if not d:
            return
        label = self.label(el, f"part-{len(out) + 1}")
        where = f"{self.path}: {where}, part {label!r}"
        data = self._polylines.get(d)
        if data is None:  # an element drawn by several <use>s is sampled once
            data = self._polylines[d] = _PathData(d)
        outlines = _Outlines(data, m, tag not in ("line", "polyline"), where)
        if not (self.deferred and _DRAWS.search(d)):
            if not outlines()[0]:
                return
        if tag in _MARKABLE:
            for k in _MARKERS:
                self.refer("marker", style.get(k))
        style = dict(style)
        width = self.stroke_width(style, m, vp)
        if width is not None:
            style["stroke-width"] = width
        style = tuple((k, style[k]) for k in STYLE_PROPS if k in style)
        if self.deferred:
            out.append(DeferredPart(label, style, outlines))
        else:
            contours, closed, nodes = outlines()
            out.append(Part(label, contours, closed, style, nodes))

    def stroke_width(self, style: dict, m, vp) -> str | None:
        """``stroke-width`` in root user units: in px, times the scale of the element's
        transforms; kept as written when it is a plain number and nothing scales it."""
        s = _scale(m)
        sw = style.get("stroke-width")
        if sw is None:
            return _fmt(s) if s != 1.0 and style.get("stroke", "none") != "none" else None
        if s == 1.0 and is_plain(sw):
            return sw
        w = length(sw, None, vp)
        return sw if w is None else _fmt(w * s)


#: A drawing command: path data with one draws a segment (a moveto alone, or with only
#: closepaths, may draw nothing, and is sampled at once to tell).
_DRAWS = re.compile(r"[LlHhVvCcSsQqTtAa]")


class _PathData:
    """One element's path data, sampled once however many parts use it."""

    __slots__ = ("d", "polylines")

    def __init__(self, d: str):
        self.d, self.polylines = d, None

    def sampled(self) -> list:
        if self.polylines is None:
            self.polylines = path_to_polylines(self.d, nodes=True)
        return self.polylines

    # what travels to another process is the path data, not its samples: a batch's frames come
    # back from a worker as light as they went (13.5 MB a 256-frame batch with them, 4.6 MB without)
    def __getstate__(self) -> str:
        return self.d

    def __setstate__(self, d: str) -> None:
        self.d, self.polylines = d, None


class _Outlines:
    """A part's contours in root user space, sampled from its path data when first asked for:
    ``() -> (contours, closed, nodes)``, raising :class:`InputError` naming the part (``where``)."""

    __slots__ = ("data", "matrix", "closable", "where", "value")

    def __init__(self, data: _PathData, matrix, closable: bool, where: str):
        self.data, self.matrix, self.closable, self.where, self.value = data, matrix, closable, where, None

    def __call__(self) -> tuple[tuple, tuple, tuple]:
        if self.value is None:
            try:
                polylines = self.data.sampled()
            except InputError as exc:
                raise InputError(f"{self.where}: {exc}") from None
            contours, closed, nodes = [], [], []
            for z, is_closed, drawn in polylines:
                z = apply(self.matrix, z)
                if not np.all(np.isfinite(z)):
                    raise InputError(f"{self.where}: NaN or infinite coordinates")
                contours.append(z)
                closed.append(is_closed and self.closable)
                nodes.append(drawn)
            self.value = (tuple(contours), tuple(closed), tuple(nodes))
        return self.value

    def __getstate__(self) -> tuple:
        return self.data, self.matrix, self.closable, self.where

    def __setstate__(self, state: tuple) -> None:
        (self.data, self.matrix, self.closable, self.where), self.value = state, None


def _unpainted(style: dict) -> bool:
    """Neither filled nor stroked: ``fill`` none (it defaults to black) and ``stroke`` none (its
    default)."""
    return (style.get("fill", "").strip().lower() in _NO_PAINT
            and style.get("stroke", "none").strip().lower() in _NO_PAINT)


_NO_PAINT = ("none", "transparent")


def _is_layer(el) -> bool:
    return _local(el.tag) == "g" and el.get(f"{{{INKSCAPE_NS}}}groupmode") == "layer"


def _is_guide(el) -> bool:
    """A sublayer labelled ``guide...`` (``svgretarget keys`` writes one in each pose layer)."""
    return _is_layer(el) and (el.get(f"{{{INKSCAPE_NS}}}label") or "").strip().lower().startswith("guide")


def _page(root) -> Page:
    return Page(root.get("width"), root.get("height"), root.get("viewBox"))


def read_layers(path: str, include_hidden_layers: bool = True, tolerant: bool = False,
                deferred: bool = False, empty_ok: bool = False) -> Document:
    """Read an SVG whose layers (or, without layers, top-level groups) are key poses or frames.

    Parameters
    ----------
    path : str
        An SVG file, plain or gzip-compressed.
    include_hidden_layers : bool
        Layers hidden in Inkscape are still poses (Inkscape shows one layer at a time); hidden
        elements inside a layer are always skipped.
    tolerant : bool
        Return a layer that cannot be read as a drawing with ``error`` set instead of raising.
    deferred : bool
        Parts as :class:`DeferredPart`: path data is sampled (and its errors raised) when the
        contours are first asked for.
    empty_ok : bool
        A layer with nothing drawable is a drawing of no parts, not an error (for inspection).

    Returns
    -------
    Document
        ``layers`` in document order, each a :class:`Drawing` with at least one part;
        ``left_out`` what the layers left out.
    """
    root = _parse_xml(path)
    reader = _Reader(path, root, include_hidden_layers)
    reader.deferred = deferred
    groups = [el for el in root if _is_layer(el)]
    if not groups:
        groups = [el for el in root if _local(el.tag) == "g"]
    if not groups:
        raise InputError(f"{path}: no layers or top-level groups: expected one per pose")
    layers = [_layer(reader, g, i, tolerant, empty_ok) for i, g in enumerate(groups, start=1)]
    return Document(path, _page(root), tuple(layers), leftout.merge(*(d.left_out for d in layers)))


def _said(left: list) -> str:
    """`` (left out: ...)`` for an error, when something was."""
    return f" ({leftout.line(left)})" if left else ""


def _layer(reader: "_Reader", g, i: int, tolerant: bool, empty_ok: bool = False) -> Drawing:
    """One layer (or top-level group) as a drawing; with ``tolerant``, a failure becomes ``error``."""
    label = reader.label(g, f"layer-{i}")
    parts: list[Part] = []
    try:
        reader.start()
        reader.guides = 0
        matrix, style, vp = reader.context()
        reader.collect(g, matrix, style, f"layer {label!r}", parts, 0, vp)
        if not parts and not empty_ok:
            hint = " outside its guide sublayer: draw the pose in its other sublayer" if reader.guides else ""
            raise InputError(f"{reader.path}: layer {label!r} has no drawable paths{hint}{_said(reader.left)}")
    except InputError as exc:
        if not tolerant:
            raise
        return Drawing(label, (), reader.path, str(exc), tuple(reader.left))
    return Drawing(label, tuple(parts), reader.path, None, tuple(reader.left))


def read_drawing(path: str, deferred: bool = False, empty_ok: bool = False) -> tuple[Drawing, Page]:
    """Read a whole SVG file (plain or gzip-compressed) as one drawing (one frame), labelled by
    its file name (``deferred``, ``empty_ok``: see :func:`read_layers`)."""
    root = _parse_xml(path)
    reader = _Reader(path, root, False)
    reader.deferred = deferred
    parts: list[Part] = []
    label = os.path.splitext(os.path.basename(path))[0]
    reader.start()
    matrix, style, vp = reader.context()
    for child in root:
        reader.collect(child, matrix, style, f"file {os.path.basename(path)!r}", parts, 0, vp)
    if not parts and not empty_ok:
        raise InputError(f"{path}: no drawable paths{_said(reader.left)}")
    return Drawing(label, tuple(parts), path, None, tuple(reader.left)), _page(root)


#: Names that moved to their own modules, still importable from here.
_MOVED = {"FrameSource": "frames", "frame_files": "frames", "FRAME_SUFFIXES": "frames",
          "match_labels": "labels"}


def __getattr__(name: str):
    if name in _MOVED:
        import importlib

        return getattr(importlib.import_module(f".{_MOVED[name]}", __package__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
