"""Ground truth by construction, for tests, benchmarks and the shipped examples.

Keys are smooth closed outlines sampled by arc length from a common start point; a frame is a
known blend of them (point by point) under a known similarity; the true target is the same blend
of the target keys under the same similarity.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .core.contour import orient, resample


def blob(harmonics, n: int = 4096, center: complex = 0, size: float = 1.0, aspect: float = 1.0,
         samples: int = 4096) -> np.ndarray:
    """A smooth star-shaped outline ``r(t) = 1 + sum a_k cos(k t + p_k)``, resampled by arc length.

    Parameters
    ----------
    harmonics : sequence of (k, amplitude, phase)
    aspect : float
        Vertical stretch.

    Returns
    -------
    complex ndarray, shape (samples,)
        Positive orientation, starting at angle 0.
    """
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    r = 1 + sum(a * np.cos(k * t + p) for k, a, p in harmonics)
    z = r * (np.cos(t) + 1j * aspect * np.sin(t))
    return center + size * resample(orient(z), samples)


@dataclass(frozen=True)
class Frame:
    """A constructed frame: its weights and similarity, and the resulting outline."""

    weights: np.ndarray  # (K,)
    scale: complex
    translation: complex
    outline: np.ndarray  # (M,) complex


def make_frame(keys: list[np.ndarray], weights, scale: complex, translation: complex) -> Frame:
    """``scale * sum_i w_i key_i + translation``, the keys blended point by point."""
    w = np.asarray(weights, dtype=float)
    z = scale * sum(wi * k for wi, k in zip(w, keys)) + translation
    return Frame(w, complex(scale), complex(translation), z)


def redraw(z: np.ndarray, start: int = 0, reverse: bool = False) -> np.ndarray:
    """The same outline drawn from another start point and/or the other way round."""
    out = np.roll(z, -start)
    return out[::-1] if reverse else out


def bezier_path_data(z: np.ndarray, points: int = 48, precision: int = 4) -> str:
    """Closed path data of cubic Béziers through ``points`` samples of ``z`` (Catmull-Rom)."""
    idx = (np.arange(points) * len(z)) // points
    p = z[idx]
    prev, nxt = np.roll(p, 1), np.roll(p, -1)
    c1 = p + (nxt - prev) / 6
    c2 = nxt - (np.roll(p, -2) - p) / 6
    f = lambda c: f"{c.real:.{precision}f},{c.imag:.{precision}f}"  # noqa: E731
    segs = " ".join(f"C{f(a)} {f(b)} {f(e)}" for a, b, e in zip(c1, c2, nxt))
    return f"M{f(p[0])} {segs} Z"


def polyline_path_data(z: np.ndarray, precision: int = 4) -> str:
    """Closed path data of the polygon ``z``."""
    return "M" + " L".join(f"{c.real:.{precision}f},{c.imag:.{precision}f}" for c in z) + " Z"


def layered_svg(layers: list[tuple[str, list[str]]], width: float = 400, height: float = 300,
                styles: list[str] | None = None) -> str:
    """An Inkscape-layered SVG: ``layers`` is ``[(label, [d or (part name, d), ...]), ...]``."""
    head = ('<?xml version="1.0" encoding="UTF-8"?>\n'
            f'<svg xmlns="http://www.w3.org/2000/svg" '
            'xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" '
            f'width="{width}" height="{height}" viewBox="0 0 {width} {height}">\n')
    body = []
    for i, (label, paths) in enumerate(layers):
        style = ' style="display:none"' if i else ""
        body.append(f'  <g inkscape:groupmode="layer" id="layer{i + 1}" inkscape:label="{label}"{style}>\n')
        for j, item in enumerate(paths):
            name, d = item if isinstance(item, tuple) else (f"p{j + 1}", item)
            st = (styles[j] if styles and j < len(styles) else "fill:#4a90d9;stroke:#1d3f66;stroke-width:2")
            body.append(f'    <path id="{label}-{name}" inkscape:label="{name}" style="{st}" d="{d}"/>\n')
        body.append("  </g>\n")
    return head + "".join(body) + "</svg>\n"
