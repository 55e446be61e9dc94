"""Viewports and viewBoxes (SVG 1.1 sections 7.7-7.9): the matrices that nested ``<svg>`` and
``<symbol>`` elements put between their content and their parent."""

from __future__ import annotations

import math

import numpy as np


def translate(x: float, y: float) -> np.ndarray:
    return np.array([[1, 0, x], [0, 1, y], [0, 0, 1.0]])


def viewbox(text) -> tuple | None:
    """``(x, y, width, height)`` of a ``viewBox``, or ``None`` when it is missing or draws nothing."""
    if not text:
        return None
    try:
        vals = [float(v) for v in text.replace(",", " ").split()]
    except ValueError:
        return None
    if len(vals) != 4 or not all(map(math.isfinite, vals)) or vals[2] <= 0 or vals[3] <= 0:
        return None
    return tuple(vals)


def viewbox_matrix(vb: tuple, aspect: str | None, width: float, height: float) -> np.ndarray:
    """The matrix taking a viewBox onto a ``width`` x ``height`` viewport at the origin, with
    ``preserveAspectRatio`` (SVG 1.1 section 7.8).

    Examples
    --------
    >>> viewbox_matrix((0, 0, 10, 10), None, 200, 100)[:2].tolist()  # meet, centred in x
    [[10.0, 0.0, 50.0], [0.0, 10.0, 0.0]]
    """
    vx, vy, vw, vh = vb
    sx, sy = width / vw, height / vh
    words = (aspect or "").split()
    if words and words[0] == "defer":
        words = words[1:]
    align = words[0] if words else "xMidYMid"
    if align != "none":
        s = max(sx, sy) if len(words) > 1 and words[1] == "slice" else min(sx, sy)
        sx = sy = s
    tx, ty = -vx * sx, -vy * sy
    if align != "none":
        free_x, free_y = width - vw * sx, height - vh * sy
        tx += free_x / 2 if "xMid" in align else free_x if "xMax" in align else 0.0
        ty += free_y / 2 if "YMid" in align else free_y if "YMax" in align else 0.0
    return np.array([[sx, 0, tx], [0, sy, ty], [0, 0, 1.0]])
