"""SVG path data (SVG 1.1 section 8.3) into dense polylines.

svgpathtools reads the path data (``parse_path``: every command, relative and absolute, smooth
curves, arcs with flags written without separators). Its segments are taken into arrays of
control points, and every sample of a path is then evaluated at once with numpy (Bernstein
form); arcs are sampled from the centre form svgpathtools computes (SVG 1.1 appendix F.6.5).
"""

from __future__ import annotations

import re
import warnings

import sys

import numpy as np

from ..errors import InputError


def _import_svgpathtools():
    """svgpathtools, imported without scipy.integrate where nothing has imported that yet.

    ``svgpathtools.path`` imports ``scipy.integrate.quad`` (inside ``try``) only to measure arc
    lengths by quadrature, which svgretarget never asks of it; that import is 0.32 s of the 0.35 s
    svgpathtools costs a process (``python -X importtime``), a quarter of a 1000-frame job. Held
    off for the import, svgpathtools takes its own fallback; scipy.integrate imports as usual
    afterwards."""
    if "svgpathtools" in sys.modules or "scipy.integrate" in sys.modules:
        import svgpathtools
        return svgpathtools
    sys.modules["scipy.integrate"] = None  # an import of it raises ImportError
    try:
        import svgpathtools
    finally:
        if sys.modules.get("scipy.integrate", 0) is None:
            del sys.modules["scipy.integrate"]
    return svgpathtools


_svgpathtools = _import_svgpathtools()
Arc, CubicBezier, Line, QuadraticBezier = (_svgpathtools.Arc, _svgpathtools.CubicBezier, _svgpathtools.Line,
                                           _svgpathtools.QuadraticBezier)
parse_path = _svgpathtools.parse_path

#: Characters path data may hold (svgpathtools skips anything else without a word; SVG says an
#: error in path data ends the path, so we refuse it instead of reading something else).
_BAD = re.compile(r"[^MmZzLlHhVvCcSsQqTtAa0-9eE.+\-\s,]")
#: Where a subpath ends: before a moveto, and after a closepath (a command after ``Z`` without
#: ``M`` starts a new subpath at the closed one's start).
_CUT = re.compile(r"(?=[Mm])|(?<=[Zz])")
_AFTER_Z = re.compile(r"[Zz]\s*[^\sMm]")


def _read(d: str, pos: complex = 0j):
    """svgpathtools' segments of ``d``, its own errors as one-line input errors."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # a zero-radius arc is drawn as a line (F.6.2), as SVG says
            return list(parse_path(d, current_pos=pos))
    except AssertionError:  # svgpathtools cannot build an arc whose ends coincide (F.6.2 omits it)
        raise InputError(f"path data {d[:40]!r}: an arc whose ends coincide") from None
    except (ValueError, IndexError, TypeError, AttributeError) as exc:
        raise InputError(f"path data {d[:40]!r}: {str(exc).splitlines()[0][:80] or type(exc).__name__}") from None


def _subpaths(d: str) -> list[list]:
    """The segments of each subpath, in order (subpaths without segments left out)."""
    bad = _BAD.search(d)
    if bad:
        raise InputError(f"path data {d[:40]!r}: unexpected {bad.group(0)!r}")
    d = d.strip(" \t\n\r\f,")
    if not d:
        return []
    if d[0] not in "Mm":  # SVG 1.1 section 8.3.2: path data begins with a moveto
        raise InputError(f"path data {d[:40]!r}: does not begin with a moveto (M or m)")
    segs = _read(d)
    out: list[list] = []
    for s in segs:
        if not out or s.start != out[-1][-1].end:
            out.append([])
        out[-1].append(s)
    if len(out) == d.count("M") + d.count("m") and not _AFTER_Z.search(d):
        return out
    # a subpath starting where the last ended, an empty one, or commands after a Z: one subpath at
    # a time, each from the position the last left (a zero lineto marks where that is)
    out, pos = [], 0j
    for piece in _CUT.split(d):
        piece = piece.strip()
        if not piece:
            continue
        if piece[0] not in "Mm":  # after a Z: from where it closed
            piece = f"M{pos.real!r},{pos.imag!r} {piece}"
        segs = _read(piece + " l0,0", pos)
        pos = segs[-1].start
        if len(segs) > 1:
            out.append(segs[:-1])
    return out


def _as_tuple(seg) -> tuple:
    if isinstance(seg, Line):
        return ("L", (seg.start, seg.end))
    if isinstance(seg, CubicBezier):
        return ("C", (seg.start, seg.control1, seg.control2, seg.end))
    if isinstance(seg, QuadraticBezier):
        return ("Q", (seg.start, seg.control, seg.end))
    return ("A", (seg.start, seg.end, (seg.radius.real, seg.radius.imag, seg.rotation, seg.large_arc, seg.sweep)))


def parse(d: str) -> list[list[tuple]]:
    """Subpaths as lists of segments ``(kind, points)`` in absolute coordinates.

    ``kind`` is ``"L"`` (2 points), ``"C"`` (4 points), ``"Q"`` (3 points) or ``"A"`` (start,
    end, and ``(rx, ry, phi, large, sweep)``, the radii as svgpathtools scaled them to reach the
    end, F.6.6); each subpath comes with a flag saying if it is closed (ends where it starts).
    """
    out = []
    for segs in _subpaths(d):
        out.append(([_as_tuple(s) for s in segs], _closes(segs)))
    return out


def _closes(segs, scale: float = 1.0) -> bool:
    return abs(segs[-1].end - segs[0].start) <= 1e-9 * max(1.0, scale)


def _arc_points(arc: Arc, t: np.ndarray) -> np.ndarray:
    """Points of an svgpathtools arc at parameters ``t`` in [0, 1), from its centre form
    (centre, radii, start angle theta and sweep delta, F.6.5)."""
    ang = np.radians(arc.theta + arc.delta * t)
    return arc.center + arc.rot_matrix * (arc.radius.real * np.cos(ang) + 1j * arc.radius.imag * np.sin(ang))


def _arc_length(arc: Arc) -> float:
    """An arc's length, for its share of the samples (its chord can be nearly zero for a whole
    ellipse): a 16-chord polyline."""
    return float(np.sum(np.abs(np.diff(_arc_points(arc, np.linspace(0.0, 1.0, 17))))))


def _sample(segs: list, density: int) -> np.ndarray:
    """Every sample of one subpath, without its end point: a line gives its start, a curve
    ``count`` points at t = j / count, its count in proportion to its length (at least 8)."""
    rows = []  # cubic control points; lines and quadratics exactly as cubics
    curve = []
    quads, arcs = {}, []
    for j, s in enumerate(segs):
        kind = type(s)
        if kind is CubicBezier:
            rows.append((s.start, s.control1, s.control2, s.end))
        elif kind is Line:
            rows.append((s.start, s.start, s.end, s.end))
        elif kind is QuadraticBezier:
            a, c, b = s.start, s.control, s.end
            rows.append((a, a + 2 * (c - a) / 3, b + 2 * (c - b) / 3, b))
            quads[j] = abs(c - a) + abs(b - c)  # its own control polygon, not the cubic's
        else:
            rows.append((s.start,) * 4)
            arcs.append(j)
        curve.append(kind is not Line)
    ctrl = np.array(rows, dtype=complex)
    lengths = np.abs(np.diff(ctrl, axis=1)).sum(axis=1)
    for j, n in quads.items():
        lengths[j] = n
    for j in arcs:
        lengths[j] = _arc_length(segs[j])
    total = float(lengths.sum()) or 1.0
    counts = np.where(curve, np.clip(np.ceil(density * lengths / total), 8, 4 * density), 1).astype(int)
    # every sample of every segment at once: its segment and its parameter t = j / count
    seg = np.repeat(np.arange(len(rows)), counts)
    t = (np.arange(seg.size) - np.repeat(np.cumsum(counts) - counts, counts)) / counts[seg]
    u = 1 - t
    c = ctrl[seg]
    z = u * u * (u * c[:, 0] + 3 * t * c[:, 1]) + t * t * (3 * u * c[:, 2] + t * c[:, 3])
    for j in arcs:
        at = seg == j
        z[at] = _arc_points(segs[j], t[at])
    return z


def polylines(d: str, density: int = 1024) -> list[tuple[np.ndarray, bool]]:
    """Dense polylines of each subpath: ``(points (M,), closed)``; see :func:`parse`.

    Curved segments get samples in proportion to their control-polygon length (at least 8);
    a closed subpath's points do not repeat its start at the end.
    """
    out = []
    for segs in _subpaths(d):
        z = _sample(segs, density)
        if not np.all(np.isfinite(z)):
            raise InputError("path data gives NaN or infinite coordinates")
        closed = _closes(segs, float(np.max(np.abs(z))))
        if not closed:
            z = np.append(z, segs[-1].end)
        out.append((z, closed))
    return out
