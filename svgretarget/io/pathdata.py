"""A vectorised reader of SVG path data (SVG 1.1 section 8.3) into dense polylines.

Commands are tokenised with one regular expression and turned into segment arrays by a small
state machine; the curves of a path are then evaluated all at once with numpy (Bernstein form),
and elliptical arcs are converted to centre form (SVG 1.1 appendix F.6.5).
"""

from __future__ import annotations

import re

import numpy as np

from ..errors import InputError

_TOKEN = re.compile(r"([MmZzLlHhVvCcSsQqTtAa])|([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)|([^\s,])")
_ARGS = {"M": 2, "L": 2, "H": 1, "V": 1, "C": 6, "S": 4, "Q": 4, "T": 2, "A": 7, "Z": 0}


def _tokens(d: str):
    out = []
    for cmd, num, bad in _TOKEN.findall(d):
        if bad:
            raise InputError(f"path data {d[:40]!r}: unexpected {bad!r}")
        out.append(cmd if cmd else float(num))
    return out


def parse(d: str) -> list[list[tuple]]:
    """Subpaths as lists of segments ``(kind, points)`` in absolute coordinates.

    ``kind`` is ``"L"`` (2 points), ``"C"`` (4 points), ``"Q"`` (3 points) or ``"A"`` (start,
    end, and ``(rx, ry, phi, large, sweep)``); each subpath ends with a flag saying if it closed.
    """
    toks = _tokens(d)
    subpaths: list[list] = []
    cur: list = []
    pos = start = 0j
    last_ctrl = None
    last_cmd = ""
    i = 0
    cmd = None
    while i < len(toks):
        t = toks[i]
        if isinstance(t, str):
            cmd = t
            i += 1
            if cmd in "Zz":
                if cur:
                    if pos != start:
                        cur.append(("L", (pos, start)))
                    subpaths.append((cur, True))
                    cur = []
                pos = start
                last_cmd = "Z"
                continue
        elif cmd is None or cmd in "Zz":
            raise InputError(f"path data {d[:40]!r}: numbers before a command")
        up = cmd.upper()
        n = _ARGS[up]
        args = toks[i:i + n]
        if len(args) < n or any(isinstance(a, str) for a in args):
            raise InputError(f"path data {d[:40]!r}: command {cmd!r} needs {n} numbers")
        i += n
        rel = cmd.islower()
        base = pos if rel else 0j

        def pt(k):
            return complex(args[k], args[k + 1]) + base

        if up == "M":
            if cur:
                subpaths.append((cur, False))
                cur = []
            pos = start = pt(0)
            cmd = "l" if rel else "L"  # further pairs are lineto
            last_ctrl = None
            last_cmd = "M"
            continue
        if up == "L":
            end = pt(0)
            cur.append(("L", (pos, end)))
        elif up == "H":
            end = complex(args[0] + (pos.real if rel else 0), pos.imag)
            cur.append(("L", (pos, end)))
        elif up == "V":
            end = complex(pos.real, args[0] + (pos.imag if rel else 0))
            cur.append(("L", (pos, end)))
        elif up == "C":
            c1, c2, end = pt(0), pt(2), pt(4)
            cur.append(("C", (pos, c1, c2, end)))
            last_ctrl = c2
        elif up == "S":
            c1 = 2 * pos - last_ctrl if last_cmd in "CS" and last_ctrl is not None else pos
            c2, end = pt(0), pt(2)
            cur.append(("C", (pos, c1, c2, end)))
            last_ctrl = c2
        elif up == "Q":
            c, end = pt(0), pt(2)
            cur.append(("Q", (pos, c, end)))
            last_ctrl = c
        elif up == "T":
            c = 2 * pos - last_ctrl if last_cmd in "QT" and last_ctrl is not None else pos
            end = pt(0)
            cur.append(("Q", (pos, c, end)))
            last_ctrl = c
        else:  # A
            end = complex(args[5], args[6]) + base
            cur.append(("A", (pos, end, (abs(args[0]), abs(args[1]), args[2], bool(args[3]), bool(args[4])))))
        if up not in "CSQT":
            last_ctrl = None
        last_cmd = up
        pos = end
    if cur:
        subpaths.append((cur, False))
    return subpaths


def _arc_points(p0: complex, p1: complex, params, t: np.ndarray) -> np.ndarray:
    """Points of an SVG arc at parameters ``t`` in [0, 1) (F.6.5: endpoint to centre)."""
    rx, ry, phi_deg, large, sweep = params
    if p0 == p1:
        return np.full(t.shape, p0)
    if rx == 0 or ry == 0:  # F.6.2: a zero radius makes a straight line
        return p0 + (p1 - p0) * t
    phi = np.radians(phi_deg)
    rot = complex(np.cos(phi), np.sin(phi))
    d = (p0 - p1) / 2 / rot
    x1, y1 = d.real, d.imag
    lam = (x1 / rx) ** 2 + (y1 / ry) ** 2
    if lam > 1:  # F.6.6: radii too small are scaled up
        rx, ry = rx * np.sqrt(lam), ry * np.sqrt(lam)
    num = rx * rx * ry * ry - rx * rx * y1 * y1 - ry * ry * x1 * x1
    den = rx * rx * y1 * y1 + ry * ry * x1 * x1
    coef = np.sqrt(max(num, 0.0) / den) if den > 0 else 0.0
    if large == sweep:
        coef = -coef
    cx, cy = coef * rx * y1 / ry, -coef * ry * x1 / rx
    centre = complex(cx, cy) * rot + (p0 + p1) / 2
    a0 = np.arctan2((y1 - cy) / ry, (x1 - cx) / rx)
    a1 = np.arctan2((-y1 - cy) / ry, (-x1 - cx) / rx)
    delta = a1 - a0
    if sweep and delta < 0:
        delta += 2 * np.pi
    elif not sweep and delta > 0:
        delta -= 2 * np.pi
    ang = a0 + delta * t
    return centre + rot * (rx * np.cos(ang) + 1j * ry * np.sin(ang))


_LETTERS = re.compile(r"[A-DF-Za-df-z]")
_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


_SEPARATORS = str.maketrans({c: " " for c in "MmCcZz,"})


def _cubic_only(d: str):
    """Control points (S, 4) of a path that is one ``M`` then cubics (``C`` or ``c``, implicit
    repeats) and an optional ``Z``: what Inkscape and most tools write for smooth outlines.
    ``None`` for anything else (the general reader takes it)."""
    letters = _LETTERS.findall(d)
    if len(letters) < 2 or letters[0] not in "Mm" or letters[1] not in "Cc":
        return None
    closed = letters[-1] in "Zz"
    middle = letters[1:-1] if closed else letters[1:]
    if any(c != letters[1] for c in middle) or (closed and not d.rstrip().endswith(letters[-1])):
        return None
    cut = d.index(letters[1])
    head = _NUMBER.findall(d[:cut])
    if len(head) != 2 or "_" in d:  # float() would read "1_0"; the general reader refuses it
        return None
    try:  # numbers apart by spaces or commas; compact forms ("1.5-2", ".5.5") go to the regex
        body = np.array(d[cut:].translate(_SEPARATORS).split(), dtype=float)
    except ValueError:
        body = np.array(_NUMBER.findall(d[cut:]), dtype=float)
    if not body.size or body.size % 6:
        return None
    start = complex(float(head[0]), float(head[1]))
    xy = body.reshape(-1, 3, 2)
    pts = xy[..., 0] + 1j * xy[..., 1]  # (S, 3): c1, c2, end
    if letters[1] == "c":
        # relative: each segment's points are offsets from the segment's start
        ends = start + np.cumsum(pts[:, 2])
        starts = np.concatenate([[start], ends[:-1]])
        pts = pts + starts[:, None]
    starts = np.concatenate([[start], pts[:-1, 2]])
    return np.column_stack([starts, pts]), closed


def _fast(ctrl: np.ndarray, closed: bool, density: int) -> list[tuple[np.ndarray, bool]]:
    lengths = np.abs(np.diff(ctrl, axis=1)).sum(axis=1)
    end, first = ctrl[-1, 3], ctrl[0, 0]
    gap = closed and end != first  # Z draws a straight closing segment (as the general reader)
    total = (float(lengths.sum()) + (abs(first - end) if gap else 0.0)) or 1.0
    counts = np.clip(np.ceil(density * lengths / total), 8, 4 * density).astype(int)
    # every sample of every segment at once: its segment and its parameter t = j / count
    seg = np.repeat(np.arange(len(ctrl)), counts)
    t = (np.arange(seg.size) - np.repeat(np.cumsum(counts) - counts, counts)) / counts[seg]
    u = 1 - t
    c = ctrl[seg]
    z = u * u * (u * c[:, 0] + 3 * t * c[:, 1]) + t * t * (3 * u * c[:, 2] + t * c[:, 3])
    if gap:
        z = np.append(z, end)
    if not np.all(np.isfinite(z)):
        raise InputError("path data gives NaN or infinite coordinates")
    if not closed:
        closed = abs(end - first) <= 1e-9 * max(1.0, float(np.max(np.abs(z))))
    if not closed:
        z = np.append(z, end)
    return [(z, bool(closed))]


def polylines(d: str, density: int = 1024) -> list[tuple[np.ndarray, bool]]:
    """Dense polylines of each subpath: ``(points (M,), closed)``; see :func:`parse`.

    Curved segments get samples in proportion to their control-polygon length (at least 8).
    """
    quick = _cubic_only(d)
    if quick is not None:
        return _fast(*quick, density)
    out = []
    for segs, closed in parse(d):
        lengths = [_ctrl_length(s) for s in segs]
        total = sum(lengths) or 1.0
        counts = [1 if s[0] == "L" else int(min(max(np.ceil(density * n / total), 8), 4 * density))
                  for s, n in zip(segs, lengths)]
        pieces: list = [None] * len(segs)
        cubic = [j for j, s in enumerate(segs) if s[0] in "CQ"]
        for j, s in enumerate(segs):
            if s[0] == "L":
                pieces[j] = np.array([s[1][0]])
            elif s[0] == "A":
                pieces[j] = _arc_points(s[1][0], s[1][1], s[1][2], np.arange(counts[j]) / counts[j])
        for k in sorted({int(counts[j]) for j in cubic}):
            group = [j for j in cubic if counts[j] == k]
            ctrl = np.array([_as_cubic(segs[j]) for j in group])  # (G, 4)
            t = (np.arange(k) / k)[:, None]
            basis = np.hstack([(1 - t) ** 3, 3 * t * (1 - t) ** 2, 3 * t**2 * (1 - t), t**3])
            pts = ctrl @ basis.T  # (G, k)
            for j, row in zip(group, pts):
                pieces[j] = row
        if not pieces:
            continue
        z = np.concatenate(pieces)
        if not np.all(np.isfinite(z)):
            raise InputError("path data gives NaN or infinite coordinates")
        end = segs[-1][1][1] if segs[-1][0] == "A" else segs[-1][1][-1]
        if not closed:
            closed = abs(end - segs[0][1][0]) <= 1e-9 * max(1.0, float(np.max(np.abs(z))))
        if not closed:
            z = np.append(z, end)
        out.append((z, bool(closed)))
    return out


def _ctrl_length(seg) -> float:
    """A segment's length, for its share of the samples: the control polygon of a curve (at least
    its length), the arc itself for an arc (its chord can be nearly zero for a whole ellipse)."""
    kind, p = seg
    if kind == "A":
        pts = _arc_points(p[0], p[1], p[2], np.linspace(0.0, 1.0, 17))
        return float(np.sum(np.abs(np.diff(pts))))
    return sum(abs(b - a) for a, b in zip(p[:-1], p[1:]))


def _as_cubic(seg) -> tuple:
    kind, p = seg
    if kind == "C":
        return p
    a, c, b = p  # quadratic as an exact cubic
    return (a, a + 2 * (c - a) / 3, b + 2 * (c - b) / 3, b)
