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
