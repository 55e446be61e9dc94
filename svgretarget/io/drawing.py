"""What the reader gives: drawings of parts, the page they are on, and the document of layers."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Part:
    """One drawn element: its subpaths as dense polylines in root user space, and its style.

    Attributes
    ----------
    label : str
        ``inkscape:label``, else ``id``, else ``part-<n>`` (1-based document order).
    contours : tuple of complex ndarray, each shape (M,)
    closed : tuple of bool
    style : tuple of (property, value) pairs, resolved with inheritance; ``stroke-width`` in root
        user units (scaled by the element's transforms)
    nodes : tuple of svgretarget.io.pathdata.Nodes, per contour
        The nodes the artist drew (empty when not known, e.g. a traced raster).
    """

    label: str
    contours: tuple
    closed: tuple
    style: tuple = ()
    nodes: tuple = ()


class DeferredPart(Part):
    """A :class:`Part` whose path data is sampled when its contours are first asked for.

    The frames of a long job are read this way: the reading process only walks the XML, and the
    path data is sampled where the frame is used (a worker process, when there are several).
    ``outlines`` is a callable giving ``(contours, closed, nodes)``; it raises the
    :class:`~svgretarget.errors.InputError` that reading would have raised, naming the part.
    """

    def __init__(self, label: str, style: tuple, outlines):
        object.__setattr__(self, "label", label)
        object.__setattr__(self, "style", style)
        object.__setattr__(self, "_outlines", outlines)

    @property
    def contours(self) -> tuple:
        return self._outlines()[0]

    @property
    def closed(self) -> tuple:
        return self._outlines()[1]

    @property
    def nodes(self) -> tuple:
        return self._outlines()[2]


@dataclass(frozen=True)
class Drawing:
    """One key pose or one frame: its label and parts in document (z) order.

    ``left_out`` lists what was not read, as ``(kind, "#id" or "")`` (see :mod:`.leftout`).
    """

    label: str
    parts: tuple
    source: str = ""
    error: str | None = None  # why the drawing could not be read (tolerant reading only)
    left_out: tuple = ()


class DeferredDrawing(Drawing):
    """A :class:`Drawing` whose parts are made when first asked for, by ``make()`` (a picklable
    callable raising :class:`~svgretarget.errors.InputError` when it cannot): raster frames are
    traced this way where they are used, in a worker when there are several."""

    def __init__(self, label: str, source: str, make):
        for name, value in (("label", label), ("source", source), ("error", None), ("left_out", ()),
                            ("_make", make), ("_parts", None)):
            object.__setattr__(self, name, value)

    @property
    def parts(self) -> tuple:
        if self._parts is None:
            object.__setattr__(self, "_parts", tuple(self._make()))
            object.__setattr__(self, "_make", None)  # what it was made from (pixels) can go
        return self._parts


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
    left_out: tuple = ()  # of every layer (see leftout.merge)
