"""Writing retargeted frames and the animated SVG (SMIL ``<animate attributeName="d">``)."""

from __future__ import annotations

import dataclasses
import hashlib
import os
import re
import tempfile
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .svgread import Page

_UMASK = os.umask(0)
os.umask(_UMASK)


@dataclass(frozen=True)
class OutPart:
    """One output path: its contours (closed polygons) and its style pairs."""

    label: str
    contours: tuple  # per subpath: polygon (N,) or cubic Bézier control points (S, 4), complex
    style: tuple = ()
    closed: tuple = ()  # per contour; empty means all closed
    d: str = ""  # the path data, when already formatted (see :func:`with_path_data`)
    nodetypes: str = ""  # Inkscape's sodipodi:nodetypes of the path data (Béziers), for the layered file


def with_path_data(parts: list[OutPart], precision: int) -> list[OutPart]:
    """The parts with their path data formatted once, for outputs that share them."""
    return [dataclasses.replace(p, d=path_data(p.contours, precision, p.closed)) for p in parts]


def _num(v: float, precision: int) -> str:
    s = f"{v:.{precision}f}"
    if "." in s:
        s = s.rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def path_data(contours, precision: int = 3, closed=()) -> str:
    """Path data, one subpath per contour: a polygon ``(N,)`` as ``M x,y x,y ... Z`` (implicit
    lineto), cubic Béziers ``(S, 4)`` as ``M P0 C P1 P2 P3 ...Z``; no ``Z`` where ``closed`` says
    a contour is open.

    Every polygon of N points gives the same command structure, so any two outputs of the same
    part interpolate in an ``<animate attributeName="d">`` (SVG 1.1 section 19.2.9).
    """
    out = []
    for i, z in enumerate(contours):
        z = np.asarray(z)
        end = "Z" if (not closed or closed[i]) else ""
        if z.ndim == 2:  # Béziers: M P0 C P1 P2 P3 P1 P2 P3 ... (C repeats implicitly)
            pts = np.concatenate([z[:1, 0], z[:, 1:].ravel()])
            xy = _pairs(pts, precision)
            out.append("M" + xy[0] + "C" + " ".join(xy[1:]) + end)
        else:
            out.append("M" + " ".join(_pairs(z, precision)) + end)
    return "".join(out)


def _pairs(z: np.ndarray, precision: int) -> list[str]:
    """``"x,y"`` of each point, rounded to ``precision`` decimals in their shortest form: no
    trailing zeros, no ``-0``."""
    xy = np.round(np.column_stack([np.real(z), np.imag(z)]).ravel(), precision) + 0.0  # -0.0 + 0.0 is 0.0
    # repr of a rounded float is its shortest decimal; only whole numbers keep a ".0" to drop
    text = ("%r,%r " * (xy.size // 2)) % tuple(xy.tolist())
    return text.replace(".0,", ",").replace(".0 ", " ").split()


def atomic_write(path: str, text) -> str:
    """Write ``text`` (a string or bytes, or an iterable of them written in turn) to ``path`` through a
    temporary file and a rename, so that no reader sees half a file.

    Returns
    -------
    str
        The SHA-256 of the bytes written (for the folder's manifest).
    """
    folder = os.path.dirname(os.path.abspath(path))
    tmp = os.path.join(folder, f".{os.path.basename(path)}.svgretarget-tmp")
    try:
        os.makedirs(folder, exist_ok=True)
        # a fixed name, created with the umask's permissions (no chmod); a name left by a run
        # that was killed, or taken by a run at the same time, falls back to a random one
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:
            fd, tmp = tempfile.mkstemp(dir=folder, prefix=".svgretarget-", suffix=".tmp")
            os.chmod(tmp, 0o666 & ~_UMASK)
    except OSError as exc:
        raise InputError(f"{path}: cannot write here: {exc.strerror or exc}") from None
    sha = hashlib.sha256()
    try:
        with os.fdopen(fd, "wb") as fh:
            for piece in ((text,) if isinstance(text, (str, bytes)) else text):
                data = piece.encode("utf-8") if isinstance(piece, str) else bytes(piece)
                sha.update(data)
                fh.write(data)
        os.replace(tmp, path)
    except BaseException as exc:
        if os.path.exists(tmp):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise InputError(f"{path}: cannot write: {exc.strerror or exc}") from None
        raise
    return sha.hexdigest()


def _escape(text: str) -> str:
    """An attribute value as ElementTree (and so svgwrite) writes it (XML 1.0 section 3.3.3: line
    ends kept as references): for the frame labels filled into the layered file's slots."""
    for a, b in (("&", "&amp;"), ("<", "&lt;"), (">", "&gt;"), ('"', "&quot;"), ("\r", "&#13;"),
                 ("\n", "&#10;"), ("\t", "&#09;")):
        if a in text:
            text = text.replace(a, b)
    return text


def _drawing(page: Page, extra: dict | None = None):
    """An svgwrite drawing of the page: its size (without both sizes, the SVG 1.1 defaults of
    section 5.1.2, written out) and viewBox."""
    import svgwrite

    sized = page.width is not None and page.height is not None
    dwg = svgwrite.Drawing(size=(page.width, page.height) if sized else ("100%", "100%"), profile="full",
                           debug=False)
    if page.viewbox:
        dwg.attribs["viewBox"] = page.viewbox
    dwg.attribs.update(extra or {})
    return dwg


def _text(dwg, meta: str | None, body: str = "") -> str:
    """The drawing's text, its ``<metadata>`` (and ``body``) first in place of svgwrite's empty
    ``<defs />``."""
    return dwg.tostring().replace("<defs />", (meta or "") + body, 1) + "\n"


def metadata(version: str, digest: str) -> str:
    """A ``<metadata>`` element naming the tool version and the job digest (SVG 1.1 section 21)."""
    return (f'<metadata><svgretarget:run xmlns:svgretarget="urn:svgretarget:1" version="{version}" '
            f'job="{digest}" /></metadata>')


def _path(dwg, part: OutPart, d: str, id_: str, label: bool = False):
    """An svgwrite ``<path>`` of a part (svgwrite writes attributes in name order and leaves
    empty ones out)."""
    el = dwg.path(d=d, id=id_)
    if label:  # ids must be unique per file; Inkscape's Objects panel shows the part's name
        el.attribs["inkscape:label"] = part.label
        if part.nodetypes:  # Inkscape's node tool shows cusp and smooth nodes as such
            el.attribs["sodipodi:nodetypes"] = part.nodetypes
    el.attribs.update(dict(part.style))
    return el


_SLOT = re.compile(r"@@svgretarget-slot-(\d+)@@")


def _slot(i: int) -> str:
    return f"@@svgretarget-slot-{i}@@"


def _pieces(text: str) -> list:
    """Serialised SVG cut at its slots: literal strings, and slot numbers where values go.
    (Path data and the slots hold no characters XML would escape, so filling a slot gives the
    bytes the value itself would have given.)"""
    bits = _SLOT.split(text)
    return [int(b) if i % 2 else b for i, b in enumerate(bits)]


def _fill(pieces: list, values) -> list[str]:
    return [values[p] if isinstance(p, int) else p for p in pieces]


class FrameTemplate:
    """The SVG of one output frame, built once by svgwrite with a slot for each path's data;
    every frame of a job then only fills the slots (all frames share page, parts and styles)."""

    def __init__(self, page: Page, parts: list[OutPart], meta: str | None = None):
        dwg = _drawing(page)
        for i, p in enumerate(parts):
            dwg.add(_path(dwg, p, _slot(i), p.label))
        self.pieces = _pieces(_text(dwg, meta))

    def fill(self, data: list[str]) -> str:
        """The frame's text, given each part's path data."""
        return "".join(_fill(self.pieces, data))


def frame_svg(page: Page, parts: list[OutPart], precision: int = 3, meta: str | None = None) -> str:
    """The SVG text of one retargeted frame."""
    return FrameTemplate(page, parts, meta).fill([p.d or path_data(p.contours, precision, p.closed)
                                                  for p in parts])


INKSCAPE_NS = "http://www.inkscape.org/namespaces/inkscape"
SODIPODI_NS = "http://sodipodi.sourceforge.net/DTD/sodipodi-0.dtd"


class LayerTemplate:
    """One frame of the layered file, an Inkscape layer (``<g inkscape:groupmode="layer">``)
    labelled like the source frame and hidden unless it is the first: built once by svgwrite
    with slots for the frame's number, its label and each path's data."""

    def __init__(self, parts: list[OutPart]):
        import svgwrite

        dwg = svgwrite.Drawing(profile="full", debug=False)
        self.pieces = []
        for first in (True, False):
            g = dwg.g(id=f"frame-{_slot(0)}")
            g.attribs.update({"inkscape:groupmode": "layer", "inkscape:label": _slot(1)})
            if not first:
                g.attribs["style"] = "display:none"
            for j, p in enumerate(parts):
                g.add(_path(dwg, p, _slot(j + 2), f"{p.label}-{_slot(0)}", label=True))
            self.pieces.append(_pieces(g.tostring()))

    def fill(self, data: list[str], label: str, index: int) -> str:
        """Layer ``index`` (0-based), given each part's path data."""
        return "".join(_fill(self.pieces[index > 0], [f"{index + 1:04d}", _escape(label)] + list(data)))


def layered_frame(parts: list[OutPart], label: str, index: int, precision: int = 3) -> str:
    """One frame of the layered file (see :class:`LayerTemplate`, which a job builds once)."""
    return LayerTemplate(parts).fill([p.d or path_data(p.contours, precision, p.closed) for p in parts], label,
                                     index)


def layered_shell(page: Page, meta: str | None = None) -> tuple[str, str]:
    """The layered file around its layers: ``(text before, text after)``."""
    head, _, tail = _pieces(_text(_drawing(page, {"xmlns:inkscape": INKSCAPE_NS, "xmlns:sodipodi": SODIPODI_NS}),
                                  meta, _slot(0)))
    return head, tail


def layered_svg(page: Page, frames: list[list[OutPart]], labels: list[str], precision: int = 3,
                meta: str | None = None) -> str:
    """One Inkscape file, a layer per frame labelled like the source frame, all but the first
    hidden."""
    head, tail = layered_shell(page, meta)
    layer = LayerTemplate(frames[0]) if frames else None
    return head + "".join(layer.fill([p.d or path_data(p.contours, precision, p.closed) for p in parts], label, i)
                          for i, (parts, label) in enumerate(zip(frames, labels))) + tail


def key_times(count: int, interpolate: bool) -> str:
    """``keyTimes`` of ``count`` frames, equally spaced (plus the closing 1 when tweening)."""
    times = ";".join(_num(i / count, 6) for i in range(count))
    return times + ";1" if interpolate else times


def animation_pieces(page: Page, first: list[OutPart], count: int, fps: float, precision: int = 3,
                     interpolate: bool = False, meta: str | None = None) -> list:
    """The animation as literal strings and slots: slot ``j`` takes part ``j``'s ``values``
    (every frame's path data joined by ``;``, and the first again when tweening).

    Parameters
    ----------
    first : list of OutPart
        The first frame's parts (its path data is each path's ``d``).
    count : int
        Number of frames.
    """
    dur = f"{_num(count / fps, 6)}s"
    times = key_times(count, interpolate)
    dwg = _drawing(page)
    for j, part in enumerate(first):
        el = _path(dwg, part, part.d or path_data(part.contours, precision, part.closed), part.label)
        anim = dwg.animate(attributeName="d", repeatCount="indefinite")
        anim.attribs.update({"dur": dur, "values": _slot(j), "keyTimes": times,
                             "calcMode": "linear" if interpolate else "discrete"})
        el.add(anim)
        dwg.add(el)
    return _pieces(_text(dwg, meta))


def animation_svg(page: Page, frames: list[list[OutPart]], fps: float, precision: int = 3,
                  interpolate: bool = False, meta: str | None = None) -> str:
    """One looping SVG animation: one path per target part, one ``d`` keyframe per frame
    (SMIL ``<animate attributeName="d">``, SVG 1.1 section 19.2.9).

    Parameters
    ----------
    frames : list over frames of lists over parts
        Every frame has the same parts with the same contour sizes.
    fps : float
        Frames per second; the animation lasts ``len(frames) / fps`` seconds.
    interpolate : bool
        Tween linearly between frames instead of showing each for ``1/fps`` s (``discrete``).
    """
    values = []
    for j in range(len(frames[0])):
        ds = [fr[j].d or path_data(fr[j].contours, precision, fr[j].closed) for fr in frames]
        values.append(";".join(ds + ds[:1] if interpolate else ds))
    pieces = animation_pieces(page, frames[0], len(frames), fps, precision, interpolate, meta)
    return "".join(_fill(pieces, values))
