"""Lengths with CSS units and percentages, in user units (SVG 1.1 section 7.10, CSS Values 3).

Absolute units are fixed ratios to the px (96 per inch). ``em`` and ``ex`` are taken at the
initial font size, 16px (the reader follows no font sizes). A percentage is of the nearest
viewport: of its width for x and width, of its height for y and height, and of
``sqrt((w**2 + h**2) / 2)`` for every other length (a radius, a stroke width).
"""

from __future__ import annotations

import math
import re

#: User units (px) per unit.
PX_PER = {"": 1.0, "px": 1.0, "in": 96.0, "cm": 96.0 / 2.54, "mm": 96.0 / 25.4, "q": 96.0 / 101.6,
          "pt": 96.0 / 72.0, "pc": 16.0, "em": 16.0, "ex": 8.0}

_LENGTH = re.compile(r"\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(%|[a-zA-Z]*)\s*$")
_LEADING = re.compile(r"\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)")

#: Which side of the viewport a percentage of each attribute is of.
AXIS = {"x": "x", "cx": "x", "x1": "x", "x2": "x", "width": "x", "rx": "x", "dx": "x",
        "y": "y", "cy": "y", "y1": "y", "y2": "y", "height": "y", "ry": "y", "dy": "y"}


def length(text, default, viewport=(100.0, 100.0), axis: str = "") -> float:
    """A length in user units.

    Parameters
    ----------
    text : str or None
        ``"10"``, ``"0.5mm"``, ``"10%"``...; an unknown unit is read as user units (the leading
        number), as before units were read.
    default
        Returned for a missing or unreadable value.
    viewport : (width, height)
        Of the nearest viewport, for percentages.
    axis : {"x", "y", ""}
        What a percentage is of: the width, the height, or the normalised diagonal.

    Examples
    --------
    >>> length("1in", 0), length("0.5mm", 0) * 25.4 / 96, length("50%", 0, (200, 80), "y")
    (96.0, 0.5, 40.0)
    """
    if text is None:
        return default
    text = str(text)
    hit = _LENGTH.match(text)
    if not hit:
        lead = _LEADING.match(text)
        return float(lead.group(1)) if lead else default
    value, unit = float(hit.group(1)), hit.group(2).lower()
    if unit == "%":
        w, h = viewport
        side = w if axis == "x" else h if axis == "y" else math.sqrt((w * w + h * h) / 2.0)
        return value * side / 100.0
    return value * PX_PER.get(unit, 1.0)


def is_plain(text) -> bool:
    """Whether a value is a bare number (user units), which the reader keeps as written."""
    hit = _LENGTH.match(str(text))
    return bool(hit) and hit.group(2) == ""
