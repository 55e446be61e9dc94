"""Tracing a raster frame into outlines: find the figure, make a soft mask, take its 0.5 contour.

The soft mask is each pixel's coverage by the figure, read from its colour as a blend of the two
colours it lies between: with ``d`` the colour distance to the background and ``D`` the largest
``d`` within 2 pixels (the figure's own colour next to the edge), coverage is ``d / D``; by a
given colour it is ``1 - d_c / D_c``; by alpha it is ``alpha``. The 0.5 level of that mask
(``skimage.measure.find_contours``, linear between pixel centres), after a [1, 2, 1] filter
each way that widens the one-pixel ramp of an anti-aliased edge so that linear interpolation
follows it, is the edge to a few hundredths of a pixel: pixel ``(row, col)`` has its centre at ``(x, y) = (col + 0.5, row + 0.5)``, so the
outlines are in the coordinates of the SVG the image was drawn from.

Only the figure's box (plus a margin) is worked on past the first colour-distance pass.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .drawing import Drawing, Part
from .raster import need

MARGIN = 3  # pixels kept around the figure's box: the soft edge and the local-maximum window


@dataclass(frozen=True)
class TraceSettings:
    figure: str = "auto"  # auto, background, alpha, colour
    background: str | None = None  # "#rrggbb"; None: from the border
    colour: str | None = None  # the figure's colour (figure: colour)
    tolerance: float = 0.1  # colour distance (0..1) still counted as the same colour
    parts: tuple = ()  # ("label=#rrggbb", ...): one part per colour
    keep: str = "largest"  # largest or all
    holes: bool = True
    min_area: float = 16.0  # pixels: smaller regions and holes are dropped
    smooth: bool = True  # a [1, 2, 1] filter on the soft mask before contouring


def parse_colour(text: str) -> np.ndarray:
    """``#rgb`` / ``#rrggbb`` (or a Pillow colour name) as RGB in 0..1."""
    t = text.strip()
    if t.startswith("#") and len(t) in (4, 7) and all(c in "0123456789abcdefABCDEF" for c in t[1:]):
        h = t[1:] if len(t) == 7 else "".join(c * 2 for c in t[1:])
        return np.array([int(h[i:i + 2], 16) for i in (0, 2, 4)], float) / 255
    try:
        from PIL import ImageColor

        return np.array(ImageColor.getrgb(t)[:3], float) / 255
    except (ImportError, ValueError):
        raise InputError(f"not a colour: {text!r} (expected #rrggbb)") from None


def _hex(rgb) -> str:
    return "#" + "".join(f"{int(round(float(c) * 255)):02x}" for c in np.clip(rgb, 0, 1))


def border_colour(rgb: np.ndarray) -> np.ndarray:
    """The median colour of the image's outermost pixels (0..1)."""
    edge = np.concatenate([rgb[0], rgb[-1], rgb[1:-1, 0], rgb[1:-1, -1]])
    return np.median(edge, axis=0) / 255


def _distance(rgb: np.ndarray, colour: np.ndarray) -> np.ndarray:
    """Euclidean RGB distance, scaled to 0..1 (black to white is 1)."""
    diff = rgb.astype(np.float32) * np.float32(1 / 255) - colour.astype(np.float32)
    return np.sqrt(np.einsum("ijk,ijk->ij", diff, diff)) * np.float32(1 / np.sqrt(3))


def _outside(rgb: np.ndarray, colour: np.ndarray, t: int) -> np.ndarray:
    """Pixels with some channel more than ``t`` (0..255) from the colour's, per channel in uint8."""
    c = np.round(np.asarray(colour) * 255).astype(int)
    m = None
    for k in range(3):
        ch = rgb[..., k]
        mk = (ch < max(c[k] - t, 0)) | (ch > min(c[k] + t, 255))
        m = mk if m is None else m | mk
    return m


def _far(rgb, colour, tol) -> np.ndarray:
    """Pixels that may be more than ``tol`` from the colour (a superset: the Euclidean distance
    over sqrt(3) is at most the largest channel difference)."""
    return _outside(rgb, colour, int(tol * 255))


def _near(rgb, colour, tol) -> np.ndarray:
    """Pixels that may be within ``tol`` of the colour (a superset: Euclidean >= Chebyshev)."""
    return ~_outside(rgb, colour, int(np.ceil(tol * 255 * np.sqrt(3))))


def _box(mask: np.ndarray, shape) -> tuple[slice, slice] | None:
    rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    if not len(rows):
        return None
    return (slice(max(rows[0] - MARGIN, 0), min(rows[-1] + MARGIN + 1, shape[0])),
            slice(max(cols[0] - MARGIN, 0), min(cols[-1] + MARGIN + 1, shape[1])))


def _soft_from_distance(d: np.ndarray, tol: float, inside_far: bool) -> np.ndarray:
    """Coverage from a distance map: ``d / D`` (background) or ``1 - d / D`` (a colour), ``D``
    the local maximum of ``d`` over 5x5 pixels."""
    from scipy.ndimage import maximum_filter

    full = np.maximum(maximum_filter(d, size=5), np.float32(max(2 * tol, 1e-3)))
    if inside_far:
        soft = np.clip(d / full, 0, 1)
        soft[d <= tol] = 0
    else:
        soft = np.clip(1 - d / full, 0, 1)
        soft[d <= tol] = 1
    return soft


def _region_contours(soft: np.ndarray, hard: np.ndarray, region: np.ndarray, holes: bool, min_area: float,
                     origin: tuple[int, int], smooth: bool = True) -> list[np.ndarray]:
    """The 0.5 contours of one region (outline first, then its holes) as complex x + iy."""
    from scipy.ndimage import label

    measure = need("skimage.measure")
    s = soft.astype(np.float64)
    s[hard & ~region] = 0  # other regions are out
    # holes: the parts of the region's complement (4-connected) that do not reach the box's edge
    lab, n = label(~region)
    if n > 1:
        edge = np.unique(np.concatenate([lab[0], lab[-1], lab[:, 0], lab[:, -1]]))
        sizes = np.bincount(lab.ravel(), minlength=n + 1)
        fill = np.ones(n + 1, bool)
        fill[edge] = False
        fill[0] = False
        if holes:
            fill &= sizes < min_area  # small holes are filled in
        if fill.any():
            s[fill[lab]] = 1
    if smooth:  # a [1, 2, 1] pass each way: a ramp of 2-3 samples, which linear interpolation follows
        from scipy.ndimage import correlate1d

        k = np.array([0.25, 0.5, 0.25])
        s = correlate1d(correlate1d(s, k, axis=0, mode="constant"), k, axis=1, mode="constant")
    s = np.pad(s, 1)
    out = []
    for c in measure.find_contours(s, 0.5):
        if len(c) < 4:
            continue
        z = (c[:, 1] - 1 + origin[1] + 0.5) + 1j * (c[:, 0] - 1 + origin[0] + 0.5)
        if np.abs(z[0] - z[-1]) < 1e-9:
            z = z[:-1]
        area = 0.5 * float(np.imag(np.sum(np.conj(z) * np.roll(z, -1))))
        out.append((abs(area), z))
    out.sort(key=lambda t: -t[0])
    return [z for i, (a, z) in enumerate(out) if i == 0 or a >= min_area]


def _regions(hard: np.ndarray, keep: str, min_area: float) -> list[np.ndarray]:
    from scipy.ndimage import label

    lab, n = label(hard, np.ones((3, 3), bool))
    if not n:
        return []
    sizes = np.bincount(lab.ravel())
    sizes[0] = 0
    if keep == "largest":
        return [lab == int(np.argmax(sizes))]
    order = [i for i in np.argsort(-sizes, kind="stable") if i and sizes[i] >= min_area]
    return [lab == i for i in order]


def trace_pixels(pixels: np.ndarray, s: TraceSettings, where: str = "") -> list[Part]:
    """The parts of one frame's figure (see the module text); raises :class:`InputError`,
    naming ``where``, when there is no figure."""
    rgb = pixels[..., :3]
    alpha = pixels[..., 3] if pixels.shape[-1] == 4 else None
    mode = s.figure
    if mode == "auto":
        border = None if alpha is None else np.concatenate([alpha[0], alpha[-1], alpha[:, 0], alpha[:, -1]])
        mode = "alpha" if (border is not None and np.median(border) < 128) else "background"
        if s.parts:
            mode = "colour"
    if mode == "alpha" and alpha is None:
        raise InputError(f"{where}: no alpha channel (trace.figure: alpha); use figure: background")
    specs: list[tuple[str, np.ndarray | None]]
    if mode == "colour":
        if s.parts:
            specs = []
            for i, item in enumerate(s.parts):
                name, _, col = item.rpartition("=")
                specs.append((name or f"part-{i + 1}", parse_colour(col)))
        elif s.colour:
            specs = [("figure", parse_colour(s.colour))]
        else:
            raise InputError("trace: figure: colour needs trace.colour or trace.parts")
    else:
        specs = [("figure", None)]
    parts = []
    for name, colour in specs:
        if mode == "alpha":
            a = alpha.astype(np.float32) * np.float32(1 / 255)
            box = _box(a > 0.5, a.shape)
            soft = None if box is None else a[box]
        elif mode == "background":
            bg = parse_colour(s.background) if s.background else border_colour(rgb)
            box = _box(_far(rgb, bg, s.tolerance), rgb.shape)
            soft = None if box is None else _soft_from_distance(_distance(rgb[box], bg), s.tolerance, True)
        else:
            box = _box(_near(rgb, colour, s.tolerance), rgb.shape)
            soft = None if box is None else _soft_from_distance(_distance(rgb[box], colour), s.tolerance, False)
        if box is None:
            what = f"no {name!r} pixels ({_hex(colour)})" if colour is not None else "no figure"
            raise InputError(f"{where}: {what}: the frame is all background")
        hard = soft > 0.5
        regions = _regions(hard, s.keep, s.min_area)
        if not regions:
            raise InputError(f"{where}: no figure: nothing stands out of the background")
        contours = []
        for region in regions:
            contours += _region_contours(soft, hard, region, s.holes, s.min_area, (box[0].start, box[1].start),
                                         s.smooth)
        if not contours:
            raise InputError(f"{where}: no figure outline could be traced")
        fill = np.median(rgb[box][regions[0]][::16], axis=0) / 255  # a sample is plenty
        parts.append(Part(name, tuple(contours), (True,) * len(contours), (("fill", _hex(fill)),)))
    return parts


def trace_frame(frame, s: TraceSettings) -> Drawing:
    """A :class:`~svgretarget.io.raster.RasterFrame` as a :class:`Drawing` of traced parts (an
    undecodable frame keeps its error); any other drawing is given back as it is."""
    if not hasattr(frame, "pixels"):
        return frame  # a vector drawing
    if frame.error or frame.pixels is None:
        return Drawing(frame.label, (), frame.source, frame.error or f"{frame.where}: not decoded")
    return Drawing(frame.label, tuple(trace_pixels(frame.pixels, s, frame.where)), frame.source)
