"""SVG transforms (SVG 1.1 section 7.6) and path data to dense polylines."""

from __future__ import annotations

import re

import numpy as np

from ..errors import InputError

_FUNC = re.compile(r"\s*(matrix|translate|scale|rotate|skewX|skewY)\s*\(([^)]*)\)\s*,?")
_NUM = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")

def parse_transform(text: str | None) -> np.ndarray:
    """The 3x3 matrix of an SVG ``transform`` attribute (functions applied right to left)."""
    m = np.eye(3)
    if not text or not text.strip():
        return m
    pos = 0
    text = text.strip()
    while pos < len(text):
        hit = _FUNC.match(text, pos)
        if not hit:
            raise ValueError(f"cannot read transform {text!r}")
        name, args = hit.group(1), [float(x) for x in _NUM.findall(hit.group(2))]
        m = m @ _one(name, args, text)
        pos = hit.end()
    if not np.all(np.isfinite(m)):
        raise ValueError(f"transform {text!r} has NaN or infinite numbers")
    return m


def _one(name: str, a: list[float], text: str) -> np.ndarray:
    need = {"matrix": (6,), "translate": (1, 2), "scale": (1, 2), "rotate": (1, 3),
            "skewX": (1,), "skewY": (1,)}[name]
    if len(a) not in need:
        raise ValueError(f"transform {text!r}: {name}() takes {' or '.join(map(str, need))} numbers")
    if name == "matrix":
        return np.array([[a[0], a[2], a[4]], [a[1], a[3], a[5]], [0, 0, 1]])
    if name == "translate":
        return np.array([[1, 0, a[0]], [0, 1, a[1] if len(a) > 1 else 0.0], [0, 0, 1]])
    if name == "scale":
        sy = a[1] if len(a) > 1 else a[0]
        return np.diag([a[0], sy, 1.0])
    if name == "rotate":
        t = np.radians(a[0])
        r = np.array([[np.cos(t), -np.sin(t), 0], [np.sin(t), np.cos(t), 0], [0, 0, 1]])
        if len(a) == 3:
            tr = np.array([[1, 0, a[1]], [0, 1, a[2]], [0, 0, 1]])
            back = np.array([[1, 0, -a[1]], [0, 1, -a[2]], [0, 0, 1]])
            return tr @ r @ back
        return r
    t = np.tan(np.radians(a[0]))
    return np.array([[1, t, 0], [0, 1, 0], [0, 0, 1]]) if name == "skewX" else np.array([[1, 0, 0], [t, 1, 0], [0, 0, 1]])


def apply(m: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Apply a 3x3 affine matrix to complex points."""
    x, y = z.real, z.imag
    with np.errstate(invalid="ignore", over="ignore"):  # callers check the result is finite
        return (m[0, 0] * x + m[0, 1] * y + m[0, 2]) + 1j * (m[1, 0] * x + m[1, 1] * y + m[1, 2])


def path_to_polylines(d: str, density: int = 1024, nodes: bool = False) -> list[tuple]:
    """Dense polylines of each subpath of SVG path data.

    Parameters
    ----------
    d : str
        Path data (SVG 1.1 section 8.3), absolute or relative, with arcs.
    density : int
        Samples for the whole path, spread over segments in proportion to their control-polygon
        length (at least 8 per curved segment).

    nodes : bool
        Give each subpath's nodes too (``(points, closed, pathdata.Nodes)``).

    Returns
    -------
    list of (points, closed)
        ``points`` is a complex array (M,) without the repeated end point of a closed subpath.
    """
    from .pathdata import polylines

    # both words have an n: most path data has none, and is not lowered to look
    if ("n" in d or "N" in d) and ("nan" in d.lower() or "inf" in d.lower()):
        raise InputError(f"path data {d[:40]!r} has NaN or infinite numbers")
    try:
        with np.errstate(all="ignore"):
            return polylines(d, density, nodes)
    except InputError:
        raise
    except (ValueError, OverflowError, ZeroDivisionError) as exc:
        raise InputError(f"cannot read path data {d[:40]!r}: {type(exc).__name__}") from None


def shape_to_d(tag: str, get) -> str | None:
    """Path data of a basic shape (SVG 1.1 section 9), or ``None`` when it draws nothing."""
    f = lambda k, default=0.0: number(get(k), default)  # noqa: E731
    if tag == "rect":
        x, y, w, h = f("x"), f("y"), f("width"), f("height")
        if w <= 0 or h <= 0:
            return None
        rx, ry = get("rx"), get("ry")
        rx = number(rx, None) if rx is not None else None
        ry = number(ry, None) if ry is not None else None
        if rx is None and ry is None:
            rx = ry = 0.0
        rx = ry if rx is None else rx
        ry = rx if ry is None else ry
        rx, ry = min(max(rx, 0.0), w / 2), min(max(ry, 0.0), h / 2)
        if rx == 0 or ry == 0:
            return f"M{x},{y} H{x + w} V{y + h} H{x} Z"
        return (f"M{x + rx},{y} H{x + w - rx} A{rx},{ry} 0 0 1 {x + w},{y + ry} V{y + h - ry} "
                f"A{rx},{ry} 0 0 1 {x + w - rx},{y + h} H{x + rx} A{rx},{ry} 0 0 1 {x},{y + h - ry} "
                f"V{y + ry} A{rx},{ry} 0 0 1 {x + rx},{y} Z")
    if tag in ("circle", "ellipse"):
        cx, cy = f("cx"), f("cy")
        if tag == "circle":
            rx = ry = f("r")
        else:
            rx, ry = f("rx"), f("ry")
        if rx <= 0 or ry <= 0:
            return None
        return (f"M{cx + rx},{cy} A{rx},{ry} 0 0 1 {cx},{cy + ry} A{rx},{ry} 0 0 1 {cx - rx},{cy} "
                f"A{rx},{ry} 0 0 1 {cx},{cy - ry} A{rx},{ry} 0 0 1 {cx + rx},{cy} Z")
    if tag == "line":
        return f"M{f('x1')},{f('y1')} L{f('x2')},{f('y2')}"
    if tag in ("polyline", "polygon"):
        nums = [float(v) for v in _NUM.findall(get("points") or "")]
        if len(nums) < 4:
            return None
        pairs = " L".join(f"{nums[i]},{nums[i + 1]}" for i in range(0, len(nums) - 1, 2))
        return "M" + pairs + (" Z" if tag == "polygon" else "")
    return None


def number(text, default):
    """The leading number of an attribute value (units ignored), or ``default``."""
    if text is None:
        return default
    hit = _NUM.match(str(text).strip())
    if not hit:
        return default
    return float(hit.group(0))
