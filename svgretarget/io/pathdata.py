"""SVG path data (SVG 1.1 section 8.3) into dense polylines.

svgpathtools reads the path data (``parse_path``: every command, relative and absolute, smooth
curves, arcs with flags written without separators). Its segments are taken into arrays of
control points, and every sample of a path is then evaluated at once with numpy (Bernstein
form); arcs are sampled from the centre form svgpathtools computes (SVG 1.1 appendix F.6.5).
"""

from __future__ import annotations

import math
import re
import sys
import warnings
from dataclasses import dataclass
from functools import lru_cache
from itertools import chain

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
#: The ASCII characters ``_BAD`` lets through: plain path data is checked against them with
#: ``bytes.translate``, a fifth of the regex's time on a long path.
_ALLOWED = bytes(c for c in range(128) if not _BAD.match(chr(c)))


def _read(d: str, pos: complex = 0j):
    """svgpathtools' segments of ``d``, its own errors as one-line input errors."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # a zero-radius arc is drawn as a line (F.6.2), as SVG says
            return list(parse_path(d, current_pos=pos))
    except AssertionError:  # svgpathtools cannot build an arc whose ends coincide
        return _read_empty_arcs(d, pos)
    except (ValueError, IndexError, TypeError, AttributeError) as exc:
        raise InputError(f"path data {d[:40]!r}: {str(exc).splitlines()[0][:80] or type(exc).__name__}") from None


def _read_empty_arcs(d: str, pos: complex) -> list:
    """:func:`_read` of path data with an arc whose two ends coincide, which SVG 1.1 (F.6.2)
    says to omit and svgpathtools' ``Arc`` refuses: read again with each such arc as a line of
    no length (a repeated point: the same drawing, and no node)."""
    module = sys.modules[Arc.__module__]

    def arc(start, radius, rotation, large_arc, sweep, end, *args, **kwargs):
        if start == end:
            return Line(start, end)
        return Arc(start, radius, rotation, large_arc, sweep, end, *args, **kwargs)

    module.Arc = arc  # parse_path builds arcs through this name; put back at once
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return list(parse_path(d, current_pos=pos))
    except (AssertionError, ValueError, IndexError, TypeError, AttributeError) as exc:
        raise InputError(f"path data {d[:40]!r}: {str(exc).splitlines()[0][:80] or type(exc).__name__}") from None
    finally:
        module.Arc = Arc


def _subpaths(d: str) -> list[list]:
    """The segments of each subpath, in order (subpaths without segments left out)."""
    bad = None if d.isascii() and not d.encode().translate(None, _ALLOWED) else _BAD.search(d)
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
    if len(out) == d.count("M") + d.count("m") and not _after_z(d):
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


def _after_z(d: str) -> bool:
    """``_AFTER_Z.search(d)``, tried only where ``d`` has a Z (found by ``str.find``): the regex
    alone scans the whole of a long path for one."""
    for z in "Zz":
        i = d.find(z)
        while i >= 0:
            if _AFTER_Z.match(d, i):
                return True
            i = d.find(z, i + 1)
    return False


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


def _controls(segs: list) -> tuple[np.ndarray, list, list, dict]:
    """One subpath's segments as cubic control points, in one pass.

    Returns
    -------
    ctrl : complex ndarray, shape (S, 4)
        Each segment's cubic control points: lines and quadratics exactly as cubics, an arc as
        its start four times (it is sampled from its centre form instead).
    lines, arcs : list of int
        The lines' indices (one sample each) and the arcs'.
    own : dict
        Lengths that are not the cubic control polygon's: a quadratic's own control polygon and
        an arc's length (:func:`_arc_length`), by index.
    """
    if all(type(s) is CubicBezier for s in segs):  # the common case: straight into one array
        flat = chain.from_iterable([(s.start, s.control1, s.control2, s.end) for s in segs])
        return np.fromiter(flat, complex, 4 * len(segs)).reshape(-1, 4), [], [], {}
    rows, lines, arcs, own = [], [], [], {}
    for j, s in enumerate(segs):
        kind = type(s)
        if kind is CubicBezier:
            rows.append((s.start, s.control1, s.control2, s.end))
        elif kind is Line:
            rows.append((s.start, s.start, s.end, s.end))
            lines.append(j)
        elif kind is QuadraticBezier:
            a, c, b = s.start, s.control, s.end
            rows.append((a, a + 2 * (c - a) / 3, b + 2 * (c - b) / 3, b))
            own[j] = abs(c - a) + abs(b - c)  # its own control polygon, not the cubic's
        else:
            rows.append((s.start,) * 4)
            arcs.append(j)
            own[j] = _arc_length(s)
    return np.array(rows, dtype=complex), lines, arcs, own


@lru_cache(maxsize=None)
def _basis(count: int) -> np.ndarray:
    """The factors of the cubic's Bernstein form at t = j / count, j < count, as complex (so no
    cast per product): rows ``u, 3t, u u, 3u, t, t t`` (u = 1 - t), shape (6, count)."""
    t = np.arange(count) / count
    u = 1 - t
    out = np.array([u, 3 * t, u * u, 3 * u, t, t * t], dtype=complex)
    out.flags.writeable = False  # shared by every segment with this count
    return out


def _sample(segs: list, density: int, nodes: bool = False):
    """Every sample of one subpath, without its end point: a line gives its start, a curve
    ``count`` points at t = j / count, its count in proportion to its length (at least 8).

    Parameters
    ----------
    segs : list of svgpathtools segments, length S
        One subpath, each segment starting where the last ended.
    density : int
        Samples for the whole subpath.
    nodes : bool
        Also give the subpath's nodes (see :func:`_nodes`).

    Returns
    -------
    complex ndarray, shape (M,)
        The samples; with ``nodes``, ``(samples, (index, turn))``.
    """
    ctrl, lines, arcs, own = _controls(segs)
    lengths = np.abs(ctrl[:, 1:] - ctrl[:, :-1]).sum(axis=1)  # the control polygon's
    for j, n in own.items():
        lengths[j] = n
    total = float(lengths.sum()) or 1.0
    # np.clip's NaN and bounds, in two ufuncs; a NaN count fails in np.repeat as before
    counts = np.minimum(np.maximum(np.ceil(density * lengths / total), 8), 4 * density).astype(int)
    if lines:
        counts[lines] = 1
    sizes = counts.tolist()
    b = np.concatenate([_basis(k) for k in sizes], axis=1)
    c = np.repeat(ctrl.T, counts, axis=1)  # (4, M): each segment's points once per sample
    # u u (u c0 + 3t c1) + t t (3u c2 + t c3), in the order of the scalar form
    z = b[2] * (b[0] * c[0] + b[1] * c[1]) + b[5] * (b[3] * c[2] + b[4] * c[3])
    starts = np.cumsum(counts) - counts
    for j in arcs:
        at = slice(starts[j], starts[j] + sizes[j])
        z[at] = _arc_points(segs[j], b[4, at].real)
    if not nodes:
        return z
    return z, _nodes(segs, ctrl, arcs, starts, lengths)


def _ends(ctrl: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start and end tangents of cubics (S, 4): the first control point apart from each end."""
    start, end = ctrl[:, 1].copy(), ctrl[:, 2].copy()
    at = start == ctrl[:, 0]
    if at.any():  # a handle on its node (a line, a quadratic's end): the next point along
        start[at] = np.where(ctrl[at, 2] != ctrl[at, 0], ctrl[at, 2], ctrl[at, 3])
    at = end == ctrl[:, 3]
    if at.any():
        end[at] = np.where(ctrl[at, 1] != ctrl[at, 3], ctrl[at, 1], ctrl[at, 0])
    return start - ctrl[:, 0], ctrl[:, 3] - end


def _nodes(segs: list, ctrl: np.ndarray, arcs: list, starts: np.ndarray, lengths: np.ndarray):
    """The index in the polyline of each segment's start, and the turn of the tangent there
    (degrees, between the end of the segment before, the last for the first, and the start of
    this one). Segments of no length leave no node.

    Parameters
    ----------
    segs : list, length S
    ctrl : complex ndarray, shape (S, 4)
        The segments' cubic control points (:func:`_controls`).
    arcs : list of int
        The arcs' indices: their tangents come from their centre form.
    starts : int ndarray, shape (S,)
        Where each segment's samples start.
    lengths : ndarray, shape (S,)

    Returns
    -------
    index : int ndarray, shape (K,)
    turn : ndarray, shape (K,)
    """
    t0, t1 = _ends(ctrl)
    for j in arcs:
        eps = 1e-6
        p = _arc_points(segs[j], np.array([0.0, eps, 1.0 - eps, 1.0]))
        t0[j], t1[j] = p[1] - p[0], p[3] - p[2]
    keep = lengths > 0
    if not keep.all():
        keep = np.flatnonzero(keep)
        if keep.size == 0:
            return np.zeros(0, dtype=int), np.zeros(0)
        t0, t1, starts = t0[keep], t1[keep], starts[keep]
    w = t0 * np.conj(np.concatenate((t1[-1:], t1[:-1])))  # each start against the end before
    return starts, np.degrees(np.abs(np.arctan2(w.imag, w.real)))


def polylines(d: str, density: int = 1024, nodes: bool = False) -> list[tuple]:
    """Dense polylines of each subpath: ``(points (M,), closed)``; see :func:`parse`.

    Curved segments get samples in proportion to their control-polygon length (at least 8);
    a closed subpath's points do not repeat its start at the end.

    With ``nodes``, each subpath comes as ``(points, closed, Nodes)``: where the artist's nodes
    (the segment ends) are in the points, and how sharply the tangent turns at each.
    """
    out = []
    for segs in _subpaths(d):
        z, (index, turn) = _sample(segs, density, nodes=True)  # the nodes cost next to nothing
        scale = float(np.max(np.abs(z)))
        # a NaN or infinity makes the largest |z| one; finite points may overflow |z| too
        if not math.isfinite(scale) and not np.all(np.isfinite(z)):
            raise InputError("path data gives NaN or infinite coordinates")
        closed = _closes(segs, scale)
        if not closed:
            z = np.append(z, segs[-1].end)
            turn = turn.copy()
            turn[0] = 180.0
            index, turn = np.append(index, z.shape[0] - 1), np.append(turn, 180.0)
        out.append((z, closed, Nodes(index, turn)) if nodes else (z, closed))
    return out


@dataclass(frozen=True)
class Nodes:
    """The nodes of one subpath, as drawn: ``index`` (int array) of each in the subpath's dense
    polyline, ``turn`` the angle in degrees between the tangents into and out of it (0 where the
    path runs on smoothly; 180 at the ends of an open subpath)."""

    index: np.ndarray
    turn: np.ndarray
