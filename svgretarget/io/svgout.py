"""Writing retargeted frames and the animated SVG (SMIL ``<animate attributeName="d">``)."""

from __future__ import annotations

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


def with_path_data(parts: list[OutPart], precision: int) -> list[OutPart]:
    """The parts with their path data formatted once, for outputs that share them."""
    return [OutPart(p.label, p.contours, p.style, p.closed, path_data(p.contours, precision, p.closed))
            for p in parts]


def _num(v: float, precision: int) -> str:
    s = f"{v:.{precision}f}"
    if "." in s:
        s = s.rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


# trailing zeros of fixed-point numbers, a bare ".", and "-0"
_ZEROS = re.compile(r"(\.\d*?)0+(?=[ ,CMZ]|$)")
_DOT = re.compile(r"\.(?=[ ,CMZ]|$)")
_NEGZERO = re.compile(r"(?<![\d.])-0(?=[ ,CMZ]|$)")


def _compact(text: str) -> str:
    return _NEGZERO.sub("0", _DOT.sub("", _ZEROS.sub(r"\1", text)))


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
    # one formatting pass for the whole array, then the zeros trimmed by regex
    xy = np.column_stack([np.real(z), np.imag(z)]).ravel()
    fmt = f"%.{precision}f,%.{precision}f "
    text = _compact((fmt * (xy.size // 2)) % tuple(xy.tolist()))
    return text.split()


def atomic_write(path: str, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and a rename, so no reader sees half."""
    folder = os.path.dirname(os.path.abspath(path))
    try:
        os.makedirs(folder, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=".svgretarget-", suffix=".tmp")
    except OSError as exc:
        raise InputError(f"{path}: cannot write here: {exc.strerror or exc}") from None
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; outputs are ordinary files
        os.replace(tmp, path)
    except BaseException as exc:
        if os.path.exists(tmp):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise InputError(f"{path}: cannot write: {exc.strerror or exc}") from None
        raise


def _drawing(page: Page):
    import svgwrite

    kw = {}
    if page.width is not None and page.height is not None:
        kw["size"] = (page.width, page.height)
    dwg = svgwrite.Drawing(profile="full", debug=False, **kw)
    if page.viewbox:
        dwg.attribs["viewBox"] = page.viewbox
    return dwg


def _styled(el, style):
    for k, v in style:
        el.attribs[k] = v
    return el


def metadata(version: str, digest: str) -> str:
    """A ``<metadata>`` element naming the tool version and the job digest (SVG 1.1 section 21)."""
    return (f'<metadata><svgretarget:run xmlns:svgretarget="urn:svgretarget:1" version="{version}" '
            f'job="{digest}" /></metadata>')


def _finish(dwg, meta: str | None) -> str:
    # svgwrite opens every document with an empty <defs />; metadata takes its place
    text = dwg.tostring()
    return text.replace("<defs />", meta or "", 1) + "\n"


def _paths(dwg, parent, parts: list[OutPart], precision: int, suffix: str = "", label: bool = False) -> None:
    for p in parts:
        el = dwg.path(d=p.d or path_data(p.contours, precision, p.closed), id=p.label + suffix)
        if label:  # ids must be unique per file; Inkscape's Objects panel shows the part's name
            el.attribs["inkscape:label"] = p.label
        parent.add(_styled(el, p.style))


def frame_svg(page: Page, parts: list[OutPart], precision: int = 3, meta: str | None = None) -> str:
    """The SVG text of one retargeted frame."""
    dwg = _drawing(page)
    _paths(dwg, dwg, parts, precision)
    return _finish(dwg, meta)


INKSCAPE_NS = "http://www.inkscape.org/namespaces/inkscape"


def layered_svg(page: Page, frames: list[list[OutPart]], labels: list[str], precision: int = 3,
                meta: str | None = None) -> str:
    """One Inkscape file, a layer per frame labelled like the source frame, all but the first
    hidden (Inkscape's layers are ``<g inkscape:groupmode="layer">``)."""
    dwg = _drawing(page)
    dwg.attribs["xmlns:inkscape"] = INKSCAPE_NS
    for i, (parts, label) in enumerate(zip(frames, labels)):
        g = dwg.g(id=f"frame-{i + 1:04d}")
        g.attribs["inkscape:groupmode"] = "layer"
        g.attribs["inkscape:label"] = label
        if i:
            g.attribs["style"] = "display:none"
        _paths(dwg, g, parts, precision, f"-{i + 1:04d}", label=True)
        dwg.add(g)
    return _finish(dwg, meta)


def animation_svg(page: Page, frames: list[list[OutPart]], fps: float, precision: int = 3,
                  interpolate: bool = False, meta: str | None = None) -> str:
    """One looping SVG animation: one path per target part, one ``d`` keyframe per frame.

    Parameters
    ----------
    frames : list over frames of lists over parts
        Every frame has the same parts with the same contour sizes.
    fps : float
        Frames per second; the animation lasts ``len(frames) / fps`` seconds.
    interpolate : bool
        Tween linearly between frames instead of showing each for ``1/fps`` s (``discrete``).
    """
    dwg = _drawing(page)
    count = len(frames)
    dur = f"{_num(count / fps, 6)}s"
    if interpolate:
        times = ";".join(_num(i / count, 6) for i in range(count)) + ";1"
    else:
        times = ";".join(_num(i / count, 6) for i in range(count))
    for j, first in enumerate(frames[0]):
        values = [fr[j].d or path_data(fr[j].contours, precision, fr[j].closed) for fr in frames]
        if interpolate:
            values.append(values[0])
        el = _styled(dwg.path(d=values[0], id=first.label), first.style)
        anim = dwg.animate(attributeName="d", dur=dur, repeatCount="indefinite")
        anim.attribs["values"] = ";".join(values)
        anim.attribs["keyTimes"] = times
        anim.attribs["calcMode"] = "linear" if interpolate else "discrete"
        el.add(anim)
        dwg.add(el)
    return _finish(dwg, meta)
