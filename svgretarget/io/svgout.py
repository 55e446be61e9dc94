"""Writing retargeted frames and the animated SVG (SMIL ``<animate attributeName="d">``)."""

from __future__ import annotations

import functools
import hashlib
import os
import re
import tempfile
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from . import provenance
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
    d: str = ""  # the path data, when already formatted (see :func:`frames_path_data`)
    nodetypes: str = ""  # Inkscape's sodipodi:nodetypes of the path data (Béziers), for the layered file


def frames_path_data(frames: list[list[OutPart]], precision: int) -> list[list[str]]:
    """Each frame's parts' path data (for outputs that share them), the numbers of all the
    frames formatted at once: a batch of 256 frames costs about what 170 formatted alone do (see
    :func:`_path_texts`)."""
    texts = iter(_path_texts([(p.contours, p.closed) for parts in frames for p in parts], precision))
    return [[next(texts) for _ in parts] for parts in frames]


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

    Each coordinate is written as :func:`_pairs` writes it (``repr`` of the rounded value, without
    ``.0`` or ``-0``).
    """
    return _path_texts([(contours, closed)], precision)[0]


def _repr_path_data(contours, precision: int, closed) -> str:
    """:func:`path_data`, a number at a time by :func:`_pairs`."""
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


#: Largest precision :func:`_path_texts` writes by arithmetic (``10**precision`` and every
#: rounded value times it are exact in a double).
_MAX_PRECISION = 15


def _path_texts(paths, precision: int) -> list[str]:
    """:func:`path_data` of each ``(contours, closed)`` of ``paths``, every number formatted at once.

    A coordinate ``v`` rounds to the integer ``k = rint(v * 10**precision)`` (what ``np.round``
    computes before it divides), written here digit by digit with ``precision`` places, trailing
    zeros and a bare point dropped. While ``|k| < 10**15``, ``k / 10**precision`` is the double
    nearest that decimal and its shortest repr is that decimal, so the text is :func:`_pairs`'
    exactly. Repr turns to exponents below ``1e-4``: such values, larger or non-finite ones,
    empty paths or contours and precisions past 15 take :func:`_repr_path_data`.
    """
    shapes = tuple(tuple((np.ndim(z), np.size(z)) for z in contours) + (tuple(closed),) for contours, closed in paths)
    if (not paths or not 0 <= precision <= _MAX_PRECISION
            or not all(len(s) > 1 and all(size for _, size in s[:-1]) for s in shapes)):
        return [_repr_path_data(c, precision, cl) for c, cl in paths]
    xy = np.concatenate([np.ravel(z) for contours, _ in paths for z in contours]).astype(complex, copy=False)
    k = np.rint(xy.view(np.float64)[_layout(shapes)[0]] * 10.0**precision)
    a = np.abs(k)
    top = a.max()
    if not top < 1e15 or (precision > 4 and np.any((a > 0) & (a < 10.0 ** (precision - 4)))):
        return [_repr_path_data(c, precision, cl) for c, cl in paths]
    chars, keep, places = _template(shapes, max(precision + 1, len(str(int(top)))), precision)
    chars, keep = chars.copy(), keep.copy()
    whole = places.size - precision
    # a character per row and a number per column: each operation runs along all the numbers
    np.less(k, 0, out=keep[1])  # a sign; -0.0 is not below 0
    q = np.floor(a / places[:, None])  # (D, n): a // 10**e for each place e, D digits
    digit = q + ord("0")
    digit[1:] -= 10 * q[:-1]
    chars[2:2 + whole], chars[3 + whole:-2] = digit[:whole], digit[whole:]
    np.greater_equal(q[:whole - 1], 1, out=keep[2:1 + whole])  # no leading zeros
    if precision:  # the point and each decimal stay while a decimal from there on is not zero
        rest = a - q[whole - 1:-1] * places[whole - 1:-1, None]  # (precision, n): a % 10**(precision - i)
        np.not_equal(rest, 0, out=keep[3 + whole:-2])
        keep[2 + whole] = keep[3 + whole]
    return chars.T[keep.T].tobytes().decode("ascii").split("\n")


@functools.lru_cache(maxsize=64)
def _layout(shapes: tuple) -> tuple[np.ndarray, np.ndarray]:
    """Which numbers paths of these shapes write, and the text around each.

    Parameters
    ----------
    shapes : tuple over the paths of tuples
        Each contour's ``(ndim, size)`` (a polygon (N,) or Béziers (S, 4)), then the path's
        ``closed``.

    Returns
    -------
    take : int ndarray, shape (n,)
        The ``x, y`` written, in order, of the contours' points raveled together (as floats): a
        polygon's points; a Bézier's first point, then each segment's ``P1 P2 P3``.
    around : uint8 ndarray, shape (n, 3)
        The character before each number (``M`` starting a subpath), after it (``,`` after x, a
        space, ``C`` after a Bézier's first point, ``Z`` closing a subpath) and a newline ending
        a path but the last; 0 for none.
    """
    take, around = [], []
    start = 0
    for shape in shapes:
        closed = shape[-1]
        for i, (ndim, size) in enumerate(shape[:-1]):
            xy = start + np.arange(2 * size)
            if ndim == 2:  # each segment's P0 but the first is the segment before's P3
                xy = np.concatenate([xy[:2], xy.reshape(-1, 8)[:, 2:].ravel()])
            c = np.zeros((xy.size, 3), dtype=np.uint8)
            c[0, 0] = ord("M")
            c[0::2, 1], c[1::2, 1] = ord(","), ord(" ")
            if ndim == 2:
                c[1, 1] = ord("C")
            c[-1, 1] = ord("Z") if (not closed or closed[i]) else 0
            take.append(xy)
            around.append(c)
            start += 2 * size
        around[-1][-1, 2] = ord("\n")
    around[-1][-1, 2] = 0
    return np.concatenate(take), np.concatenate(around)


@functools.lru_cache(maxsize=64)
def _template(shapes: tuple, digits: int, precision: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The characters of the numbers of paths of these shapes (see :func:`_layout`), ``digits``
    digits each, ``precision`` of them decimals, with all but the digits in place.

    Returns
    -------
    chars : uint8 ndarray, shape (digits + 5, n)
        Per number (a column): the character before, a minus sign, the integer digits, the
        point, the decimals, the character after and the newline.
    keep : bool ndarray, shape (digits + 5, n)
        Which characters are written: those around that are not 0, and the units digit.
    places : ndarray, shape (digits,)
        ``10**(digits - 1) .. 1``.
    """
    around = _layout(shapes)[1]
    whole = digits - precision
    chars = np.zeros((digits + 5, around.shape[0]), dtype=np.uint8)
    chars[0], chars[1], chars[2 + whole], chars[-2:] = around[:, 0], ord("-"), ord("."), around[:, 1:].T
    keep = chars > 0
    keep[1:-2] = False
    keep[1 + whole] = True
    return chars, keep, 10.0 ** np.arange(digits - 1, -1, -1)


def atomic_write(path: str, text, seal: bool = False) -> str:
    """Write ``text`` (a string or bytes, or an iterable of them written in turn) to ``path`` through a
    temporary file and a rename, so that no reader sees half a file; with ``seal``, end it with
    the seal line (:func:`svgretarget.io.provenance.seal_line`: svgretarget's own text files say so).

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
            if seal:
                line = provenance.seal_line(sha.hexdigest())
                sha.update(line)
                fh.write(line)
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
    """A ``<metadata>`` element naming the tool version and the job digest (see
    :func:`svgretarget.io.provenance.metadata`)."""
    return provenance.metadata(version, digest)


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
