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


def limbs_outline(angles, lengths, n: int = 4096, width: float = 0.35, base=None) -> np.ndarray:
    """A round body with limbs: Gaussian bumps of the radius at the given angles (radians).

    Parameters
    ----------
    angles, lengths : sequences of float
        Where each limb points and how far it reaches (in body radii).
    width : float or sequence of float
        Angular half-width of each limb.
    base : callable, optional
        ``r0(t)``, the body's radius before the limbs (default 1).
    """
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    r = np.ones(n) if base is None else base(t)
    widths = np.broadcast_to(np.asarray(width, dtype=float), (len(angles),))
    for a, length, wd in zip(angles, lengths, widths):
        d = np.angle(np.exp(1j * (t - a)))
        r = r + length * np.exp(-0.5 * (d / wd) ** 2)
    return resample(orient(r * np.exp(1j * t)), n)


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


@dataclass(frozen=True)
class Scenario:
    """A ground-truth case: keys, frames and the true retargeted outlines."""

    source_keys: list  # K outlines, or K lists of outlines with ``source_parts > 1``
    target_keys: list  # K lists of P outlines
    frames: list  # Frame per frame (outline drawn as constructed)
    truths: list  # per frame, list of P true target outlines


def blob_scenario(keys: int = 3, frames: int = 12, seed: int = 0, parts: int = 1,
                  deformation: float = 0.12, source_parts: int = 1) -> Scenario:
    """Smooth blob-like characters: source and target keys, random blends and similarities.

    Keys are one base outline with a few harmonics changed by up to ``deformation``, so that the
    keys of one character look like poses of it; weights are drawn from a Dirichlet distribution,
    rotations from +-180 degrees, scales from 0.5 to 2.
    """
    rng = np.random.default_rng(seed)

    def character(base_size, count):
        base = [(k, rng.uniform(0.02, 0.08), rng.uniform(0, 2 * np.pi)) for k in (2, 3, 4)]
        out = []
        for _ in range(keys):
            h = [(k, a + rng.uniform(-deformation, deformation) / k, p + rng.uniform(-0.5, 0.5))
                 for k, a, p in base]
            out.append(blob(h, size=base_size, aspect=rng.uniform(0.8, 1.25)))
        return out

    def assembly(count_parts):
        # a body and smaller parts (eyes, patches) that move a little between keys
        shapes = [character(1.0 if p == 0 else 0.25, keys) for p in range(count_parts)]
        offsets = [np.zeros(keys)] + [complex(*rng.uniform(-0.5, 0.5, 2)) + rng.uniform(-0.15, 0.15, keys)
                                      + 1j * rng.uniform(-0.15, 0.15, keys) for _ in range(count_parts - 1)]
        return [[shapes[p][k] + offsets[p][k] for p in range(count_parts)] for k in range(keys)]

    if source_parts == 1:
        src = character(1.0, keys)
        src_parts = [[z] for z in src]
    else:
        src_parts = assembly(source_parts)
        src = src_parts
    tgt = assembly(parts)
    out_frames, truths = [], []
    for _ in range(frames):
        w = rng.dirichlet(np.ones(keys))
        s = rng.uniform(0.5, 2.0) * np.exp(1j * rng.uniform(-np.pi, np.pi))
        t = complex(*rng.uniform(-5, 5, 2))
        out_frames.append(make_frame(src, w, s, t) if source_parts == 1 else
                          Frame(w, complex(s), complex(t),
                                [make_frame([kp[p] for kp in src_parts], w, s, t).outline
                                 for p in range(source_parts)]))
        truths.append([make_frame([tk[p] for tk in tgt], w, s, t).outline for p in range(parts)])
    return Scenario(src, tgt, out_frames, truths)


def scenario_error(result: np.ndarray, truths: list) -> np.ndarray:
    """Chamfer error (% of the true bounding-box diagonal) per frame; ``result`` is (F, P, M)."""
    from .core.metrics import chamfer_percent

    return np.array([chamfer_percent(list(r), list(t))
                     for r, t in zip(result, truths)])
