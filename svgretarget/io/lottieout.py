"""Writing the retargeted frames as one Lottie animation (the Bodymovin JSON format, 5.x).

Each target part is a shape layer: one path item per contour (holes keep the direction they were
drawn in, so nonzero filling leaves them open), then its stroke and its fill. Each path is keyed
at every frame, with the same vertices at every keyframe (the segment counts are fixed for the
whole sequence, as in the SMIL animation): hold keyframes, or linear ones closing back on the
first frame when tweening. The page's viewBox maps onto the composition's width and height
through each layer's transform, so the coordinates are the frame files' own numbers.

The JSON is written directly, not through the ``lottie`` package (0.7): on the four examples the
package took 4 to 12 times as long to build and export the same keyframes (45-150 ms against
4-30 ms) and wrote files twice the size. The tests load every file with its importer and draw it
with lottie-web.
"""

from __future__ import annotations

import json
import math

import numpy as np

from .drawing import Page
from .svgout import OutPart, _pieces, _slot
from .units import length
from .viewport import viewbox, viewbox_matrix

#: The Bodymovin version whose format this is (lottie-web 5.x plays it).
VERSION = "5.7.0"

_CAP = {"butt": 1, "round": 2, "square": 3}
_JOIN = {"miter": 1, "miter-clip": 1, "arcs": 1, "round": 2, "bevel": 3}


def paint(value: str | None, default: str | None) -> tuple | None:
    """An SVG paint as ``(r, g, b, alpha)`` in 0..1, or ``None`` for no paint.

    ``currentColor`` is black (the reader follows no ``color``); a ``url(...)`` paint draws its
    fallback colour, else nothing (the frame files carry no paint servers either).

    Examples
    --------
    >>> paint("#ff8000", None), paint("none", "black"), paint(None, "black")
    ((1.0, 0.502, 0.0, 1.0), None, (0.0, 0.0, 0.0, 1.0))
    """
    import tinycss2.color3

    text = (value if value is not None else default or "none").strip()
    if text.startswith("url("):
        text = text[text.find(")") + 1:].strip() or "none"
    if text == "none":
        return None
    if text.lower() == "currentcolor":
        return (0.0, 0.0, 0.0, 1.0)
    rgba = tinycss2.color3.parse_color(text)
    if rgba is None or isinstance(rgba, str):
        return None
    return tuple(round(float(v), 4) for v in rgba)


def _opacity(value, default: float = 1.0) -> float:
    try:
        v = float(str(value).strip().rstrip("%")) / (100.0 if str(value).strip().endswith("%") else 1.0)
    except (TypeError, ValueError):
        return default
    return min(1.0, max(0.0, v)) if math.isfinite(v) else default


def page_size(page: Page, first: list[OutPart]) -> tuple[int, int, np.ndarray]:
    """The composition's width and height (whole pixels) and the 3x3 matrix from user units
    onto it.

    The page's width and height (in px, CSS units converted); one missing is taken from the
    viewBox's aspect, both missing from the viewBox; with neither, from the first frame's
    extent. The viewBox maps as ``preserveAspectRatio="xMidYMid meet"`` (SVG 1.1 section 7.8).

    Examples
    --------
    >>> w, h, m = page_size(Page("200", "150", "0 0 400 300"), [])
    >>> (w, h), m[:2].tolist()
    ((200, 150), [[0.5, 0.0, 0.0], [0.0, 0.5, 0.0]])
    """
    vb = viewbox(page.viewbox)

    def size(text):
        if text is None or str(text).strip().endswith("%"):
            return None
        v = length(text, None)
        return v if v is not None and math.isfinite(v) and v > 0 else None

    w, h = size(page.width), size(page.height)
    if vb:
        if w is None and h is None:
            w, h = vb[2], vb[3]
        elif w is None:
            w = h * vb[2] / vb[3]
        elif h is None:
            h = w * vb[3] / vb[2]
    elif w is None or h is None:
        pts = [np.asarray(z).ravel() for p in first for z in p.contours]
        pts = np.concatenate(pts) if pts else np.zeros(1, complex)
        w = w or float(np.max(pts.real, initial=0.0)) + 1.0
        h = h or float(np.max(pts.imag, initial=0.0)) + 1.0
    W, H = max(1, int(round(w))), max(1, int(round(h)))
    m = viewbox_matrix(vb, None, W, H) if vb else np.eye(3)
    return W, H, m


def _r(v: float, digits: int = 6):
    """A number as JSON writes it, rounded; whole numbers as integers."""
    v = round(float(v), digits) + 0.0
    return int(v) if v == int(v) else v


def _static(k) -> dict:
    return {"a": 0, "k": k}


def _layer(part: OutPart, index: int, count: int, slots: list[int], matrix: np.ndarray, end: int) -> dict:
    style = dict(part.style)
    items = [{"ty": "sh", "nm": f"{part.label} {n + 1}", "ks": {"a": 1, "k": _slot(s)}}
             for n, s in enumerate(slots)]
    # Lottie draws a layer's items last to first: the stroke is listed first, so it lies on the fill
    stroke = paint(style.get("stroke"), None)
    width = length(style.get("stroke-width"), 1.0)
    if stroke is not None and width > 0:
        items.append({"ty": "st", "nm": "stroke", "c": _static([*stroke[:3], 1]),
                      "o": _static(_r(100 * stroke[3] * _opacity(style.get("stroke-opacity")), 3)),
                      "w": _static(_r(width)), "lc": _CAP.get(style.get("stroke-linecap", "butt"), 1),
                      "lj": _JOIN.get(style.get("stroke-linejoin", "miter"), 1), "ml": 4})
    fill = paint(style.get("fill"), "black")
    if fill is not None:
        items.append({"ty": "fl", "nm": "fill", "c": _static([*fill[:3], 1]),
                      "o": _static(_r(100 * fill[3] * _opacity(style.get("fill-opacity")), 3)),
                      "r": 2 if style.get("fill-rule") == "evenodd" else 1})
    sx, sy, tx, ty = matrix[0, 0], matrix[1, 1], matrix[0, 2], matrix[1, 2]
    return {"ddd": 0, "ind": index, "ty": 4, "nm": part.label, "sr": 1,
            "ks": {"o": _static(_r(100 * _opacity(style.get("opacity")), 3)), "r": _static(0),
                   "p": _static([_r(tx), _r(ty), 0]), "a": _static([0, 0, 0]),
                   "s": _static([_r(100 * sx), _r(100 * sy), 100])},
            "ao": 0, "shapes": items, "ip": 0, "op": end, "st": 0, "bm": 0}


def lottie_pieces(page: Page, first: list[OutPart], count: int, fps: float, interpolate: bool = False,
                  generator: str = "svgretarget", digest: str = "") -> list:
    """The animation's JSON as literal strings and slots: slot ``c`` takes contour ``c``'s
    keyframes (in part order, each part's contours in turn), joined by commas (see
    :func:`keyframes`).

    Parameters
    ----------
    first : list of OutPart
        The first frame's parts: their labels, styles and contour counts.
    count : int
        Number of frames; the animation runs from frame 0 to ``count`` at ``fps``.
    """
    w, h, m = page_size(page, first)
    layers, c = [], 0
    for j, part in enumerate(first):
        slots = list(range(c, c + len(part.contours)))
        c += len(part.contours)
        layers.append(_layer(part, len(first) - j, count, slots, m, count))
    doc = {"v": VERSION, "fr": _r(fps), "ip": 0, "op": count, "w": w, "h": h, "nm": "svgretarget",
           "ddd": 0, "assets": [],
           "layers": layers[::-1],  # the first layer is drawn on top: the SVG's last part
           "meta": {"g": generator, "d": digest}}
    text = json.dumps(doc, separators=(",", ":"))
    for s in range(c):
        text = text.replace(f'"{_slot(s)}"', f"[{_slot(s)}]")
    return _pieces(text)


def _xy(z: np.ndarray, precision: int) -> str:
    """``[[x,y],...]`` of points, rounded to ``precision`` decimals (whole numbers without
    ``.0``, no ``-0``)."""
    xy = np.round(np.column_stack([np.real(z), np.imag(z)]).ravel(), precision) + 0.0
    text = ("[%r,%r]," * (xy.size // 2)) % tuple(xy.tolist())
    return "[" + text[:-1].replace(".0,", ",").replace(".0]", "]") + "]"


def shape(z, closed: bool, precision: int = 3) -> str:
    """One contour as a Lottie bezier shape ``{"c","v","i","o"}``: vertices, then in- and
    out-tangents relative to their vertex.

    The vertices are the points the SVG path data gives (rounded alike), so the two draw the
    same curve: a cubic contour ``(S, 4)`` has its segments' starts as vertices (an open one
    also the last end), a polygon ``(N,)`` its points with zero tangents.

    Examples
    --------
    >>> shape(np.array([[0, 1, 2 + 1j, 3 + 1j], [3 + 1j, 2 + 2j, 1 + 2j, 0]]), True)
    '{"c":true,"v":[[0,0],[3,1]],"i":[[1,2],[-1,0]],"o":[[1,0],[-1,1]]}'
    """
    z = np.asarray(z, dtype=complex)
    r = np.round(z.real, precision) + 1j * np.round(z.imag, precision)
    if r.ndim == 2:
        v = np.concatenate([r[:1, 0], r[:-1, 3]]) if closed else np.concatenate([r[:1, 0], r[:, 3]])
        out = r[:, 1] - v[: r.shape[0]]
        inn = r[:, 2] - r[:, 3]
        if closed:
            inn = np.roll(inn, 1)  # vertex k's in-tangent comes from segment k - 1
        else:
            out = np.append(out, 0)
            inn = np.concatenate([[0], inn])
    else:
        v = r
        out = inn = np.zeros_like(r)
    c = "true" if closed else "false"
    return f'{{"c":{c},"v":{_xy(v, precision)},"i":{_xy(inn, precision)},"o":{_xy(out, precision)}}}'


def keyframes(parts: list[OutPart], frame: int, precision: int = 3, interpolate: bool = False) -> list[str]:
    """Every contour's keyframe at ``frame`` (0-based), in slot order: a hold keyframe, or one
    eased linearly to the next."""
    ease = ',"i":{"x":[1],"y":[1]},"o":{"x":[0],"y":[0]}}' if interpolate else ',"h":1}'
    return [f'{{"t":{frame},"s":[{s}]{ease}' for s in _shapes(parts, precision)]


def closing_keyframes(parts: list[OutPart], count: int, precision: int = 3) -> list[str]:
    """The keyframes at ``count`` that tween the last frame back to the first (``parts``)."""
    return [f'{{"t":{count},"s":[{s}]}}' for s in _shapes(parts, precision)]


def _shapes(parts: list[OutPart], precision: int):
    """Every contour's shape, in slot order."""
    for p in parts:
        for n, z in enumerate(p.contours):
            yield shape(z, not p.closed or bool(p.closed[n]), precision)


class KeyframeStore:
    """Each contour's keyframes, frame by frame, in one temporary binary file, with where each
    one is; read back contour by contour for :func:`lottie_pieces`' slots (so a long sequence
    is never in memory, and a job with many contours needs no file per contour)."""

    def __init__(self, fh):
        self.fh = fh
        self.spans: list[np.ndarray] = []  # per frame: offsets of its contours' keyframes and the end

    def add(self, texts: list[str]) -> None:
        start = self.fh.tell()
        data = [t.encode("ascii") for t in texts]
        self.spans.append(start + np.cumsum([0] + [len(d) for d in data]))
        self.fh.write(b"".join(data))

    def stream(self, pieces: list, closing: list[str] | None = None):
        """The text of ``pieces`` with each slot's keyframes read back (and the closing
        keyframe after them, when given)."""
        for p in pieces:
            if not isinstance(p, int):
                yield p
                continue
            for i, span in enumerate(self.spans):
                self.fh.seek(int(span[p]))
                text = self.fh.read(int(span[p + 1] - span[p])).decode("ascii")
                yield text if i == 0 else "," + text
            if closing is not None:
                yield "," + closing[p]
