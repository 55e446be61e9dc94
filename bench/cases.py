"""Benchmark sequences the method did not shape (issue 10, part 3). Not part of the test suite.

Three kinds of animated sequences with known ground truth, each frame's similarity (rotation,
scale, translation) and non-rigid pose moving smoothly from frame to frame, every frame drawn from
a random start point and direction with a random number of points:

``font``
    A variable font's own interpolation. Source glyph A, target glyph B (another glyph, or the
    same glyph of another font); keys are A and B at K axis positions (weight and/or width
    corners); frames are A at positions in between along a smooth path through axis space; the
    truth is B at the same positions under the same similarity. The correspondence between keys
    is the font's (its masters' points), not arc length.
``uneven``
    Smooth blob keys whose points are spaced unevenly along each key, a different spacing per key
    (``u + a sin(2 pi m u + p) / (2 pi m)``), blended point by point along a smooth weight path;
    the target keys correspond by the same warped parameter and are blended alike.
``articulated``
    Near-symmetric bodies (five limbs about 72 degrees apart, or an ellipse with two limbs 180
    degrees apart) posed by limb angles interpolated between key poses (poses, not blends), and
    a clearly asymmetric target built from the same angles.

Each case has a fixed seed and a fixed ``split``: about half of each kind is ``"tune"`` (choose
defaults on these) and the rest ``"report"`` (report on these only).

Fonts come from npm (``@fontsource-variable/...``) into ``bench/.cache/`` (not committed); when
npm or the network is missing the font cases are left out with a warning.

    from bench.cases import all_cases
    for case in all_cases(split="tune"):
        frames = case.frames          # list of complex outlines, redrawn
        case.scenario.truths          # per frame, [target outline]
        case.rotation                 # (F,) true rotation, radians
"""

from __future__ import annotations

import functools
import subprocess
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from svgretarget.core.contour import orient, resample, resample_at
from svgretarget.testing import Frame, Scenario, blob, limbs_outline, redraw

CACHE = Path(__file__).resolve().parent / ".cache"
KINDS = ("font", "uneven", "articulated")
FRAMES = 50
SAMPLES = 4096  # points per key and truth outline


@dataclass(frozen=True)
class Case:
    """One benchmark sequence.

    Attributes
    ----------
    name : str
    kind : {"font", "uneven", "articulated"}
    scenario : svgretarget.testing.Scenario
        ``frames[i].outline`` is the frame as the capture gets it (already redrawn from a random
        start point and direction, with 300-5000 points); ``frames[i].weights`` the nominal
        weights of the pose (bilinear in axis space for fonts, the blend or angle weights
        otherwise); ``frames[i].scale`` / ``.translation`` the true similarity.
    rotation : ndarray, shape (F,)
        True rotation of each frame, radians (``np.angle(frames[i].scale)``).
    split : {"tune", "report"}
    note : str
        What the case is (axes, glyphs, path, whether the weights extrapolate).
    """

    name: str
    kind: str
    scenario: Scenario
    rotation: np.ndarray
    split: str
    note: str = ""

    @property
    def frames(self) -> list:
        return [f.outline for f in self.scenario.frames]


# --------------------------------------------------------------------------- smooth paths

def similarity_path(frames: int, rng, turn: bool = False, size: float = 1.0):
    """A smooth similarity per frame: complex scale ``|s| e^{i theta}`` and translation.

    Rotation drifts within +-60 degrees (a few degrees a frame) or, with ``turn``, makes one full
    turn over the sequence with a wobble; scale stays in 0.7-1.4; the translation drifts by about
    ``size``.
    """
    tau = np.linspace(0.0, 1.0, frames)
    if turn:
        theta = (rng.uniform(-np.pi, np.pi) + rng.choice([-1, 1]) * 2 * np.pi * tau
                 + np.radians(8) * np.sin(2 * np.pi * rng.uniform(1, 2) * tau + rng.uniform(0, 2 * np.pi)))
    else:
        theta0 = np.radians(rng.uniform(-20, 20))
        amp = np.radians(rng.uniform(25, 40))
        theta = theta0 + amp * np.sin(2 * np.pi * rng.uniform(0.6, 1.2) * tau + rng.uniform(0, 2 * np.pi))
    lo, hi = np.log(0.7), np.log(1.4)
    mid = rng.uniform(np.log(0.85), np.log(1.15))
    amp = min(rng.uniform(0.1, 0.25), hi - mid, mid - lo)
    logs = mid + amp * np.sin(2 * np.pi * rng.uniform(0.5, 1.0) * tau + rng.uniform(0, 2 * np.pi))
    t0 = complex(*rng.uniform(-2, 2, 2)) * size
    drift = complex(*rng.uniform(-1, 1, 2)) * tau + 0.4 * np.exp(1j * (2 * np.pi * rng.uniform(0.5, 1) * tau
                                                                       + rng.uniform(0, 2 * np.pi)))
    return np.exp(logs + 1j * theta), t0 + size * drift


def weight_path(frames: int, keys: int, rng, sharpness: float = 3.0, overshoot: float = 0.0) -> np.ndarray:
    """Smooth weights (F, K) summing to 1: a softmax of slow cosines, so the path wanders between
    the keys and comes near each. ``overshoot`` o maps w to ``(1 + o) w - o / K`` (weights down to
    ``-o / K``: a real extrapolation)."""
    tau = np.linspace(0.0, 1.0, frames)[:, None]
    logits = sharpness * np.cos(2 * np.pi * rng.uniform(0.5, 1.3, keys) * tau + rng.uniform(0, 2 * np.pi, keys))
    w = np.exp(logits - logits.max(axis=1, keepdims=True))
    w /= w.sum(axis=1, keepdims=True)
    return (1 + overshoot) * w - overshoot / keys


def _redrawn(z: np.ndarray, rng) -> np.ndarray:
    z = redraw(z, int(rng.integers(0, len(z))), bool(rng.integers(0, 2)))
    return resample(z, int(rng.integers(300, 5000)))


def _sequence(name, kind, split, note, src_keys, tgt_keys, poses, weights, seed, turn, size):
    """Frames ``s * pose_src + t`` (redrawn) and truths ``s * pose_tgt + t``.

    ``poses`` yields (source outline, target outline) per frame, centred like the keys.
    """
    rng = np.random.default_rng(seed)
    scale, trans = similarity_path(len(weights), rng, turn=turn, size=size)
    frames, truths = [], []
    for (a, b), w, s, t in zip(poses, weights, scale, trans):
        frames.append(Frame(np.asarray(w, dtype=float), complex(s), complex(t), _redrawn(s * a + t, rng)))
        truths.append([s * b + t])
    sc = Scenario(list(src_keys), [[k] for k in tgt_keys], frames, truths)
    return Case(name, kind, sc, np.angle(scale), split, note)


# --------------------------------------------------------------------------- fonts

FONT_VERSION = "5.3.0"  # of every @fontsource-variable package: the cases were built on these files
# package -> (file stems in order of preference; the first present is used)
FONT_FILES = {
    "roboto-flex": ("roboto-flex-latin-full-normal", "roboto-flex-latin-standard-normal",
                    "roboto-flex-latin-wdth-normal"),
    "recursive": ("recursive-latin-full-normal", "recursive-latin-casl-normal"),
    "nunito": ("nunito-latin-wght-normal",),
    "open-sans": ("open-sans-latin-standard-normal", "open-sans-latin-wdth-normal"),
}
# the axis ranges the cases use, per package (normalised position 0..1 maps onto lo..hi)
FONT_AXES = {
    "roboto-flex": {"wght": (100, 1000), "wdth": (50, 151)},
    "recursive": {"wght": (300, 1000), "CASL": (0, 1)},
    "nunito": {"wght": (200, 1000)},
    "open-sans": {"wght": (300, 800), "wdth": (75, 100)},
}


def fetch_fonts(cache: Path = CACHE) -> bool:
    """``npm install`` the four ``@fontsource-variable`` packages into ``cache`` (once)."""
    import json

    root = cache / "node_modules" / "@fontsource-variable"
    if all((root / p).is_dir() for p in FONT_FILES):
        for p in FONT_FILES:
            version = json.loads((root / p / "package.json").read_text()).get("version")
            if version != FONT_VERSION:
                warnings.warn(f"bench fonts: {p} {version} in {cache}, the cases were built on {FONT_VERSION}")
        return True
    cache.mkdir(parents=True, exist_ok=True)
    try:
        subprocess.run(["npm", "install", "--no-save", "--no-audit", "--no-fund", "--prefix", str(cache)]
                       + [f"@fontsource-variable/{p}@{FONT_VERSION}" for p in FONT_FILES],
                       check=True, capture_output=True, timeout=300)
    except (OSError, subprocess.SubprocessError) as e:
        warnings.warn(f"bench fonts: npm install failed ({e}); font cases left out")
        return False
    return all((root / p).is_dir() for p in FONT_FILES)


def font_file(package: str, cache: Path = CACHE) -> Path | None:
    """The woff2 file of ``package`` with the most axes (latin subset), or None."""
    files = cache / "node_modules" / "@fontsource-variable" / package / "files"
    for stem in FONT_FILES[package]:
        if (files / f"{stem}.woff2").is_file():
            return files / f"{stem}.woff2"
    return None


@functools.lru_cache(maxsize=None)
def load_font(package: str, cache: Path = CACHE):
    """The ``fontTools.ttLib.TTFont`` of ``package`` (woff2, read through brotli)."""
    from fontTools.ttLib import TTFont

    path = font_file(package, cache)
    if path is None:
        raise FileNotFoundError(f"no font file for {package} under {cache}; run fetch_fonts()")
    return TTFont(str(path))


def _flatten_pen(per_segment: int):
    from fontTools.pens.basePen import BasePen

    class Flatten(BasePen):
        """Contours as dense polylines, each segment at ``per_segment`` points evenly in its
        curve parameter (quadratic and cubic Béziers, lines)."""

        def __init__(self, glyphset):
            super().__init__(glyphset)
            self.contours, self._cur = [], []
            self._t = np.arange(per_segment) / per_segment

        def _moveTo(self, p):
            self._cur = [np.array([complex(*p)])]

        def _lineTo(self, p):
            a, b = complex(*self._getCurrentPoint()), complex(*p)
            self._cur.append(a + (b - a) * self._t[1:])
            self._cur.append(np.array([b]))

        def _curveToOne(self, p1, p2, p3):
            p0 = complex(*self._getCurrentPoint())
            p1, p2, p3 = complex(*p1), complex(*p2), complex(*p3)
            t = self._t[1:]
            u = 1 - t
            self._cur.append(u ** 3 * p0 + 3 * u * u * t * p1 + 3 * u * t * t * p2 + t ** 3 * p3)
            self._cur.append(np.array([p3]))

        def _qCurveToOne(self, p1, p2):
            p0 = complex(*self._getCurrentPoint())
            p1, p2 = complex(*p1), complex(*p2)
            t = self._t[1:]
            u = 1 - t
            self._cur.append(u * u * p0 + 2 * u * t * p1 + t * t * p2)
            self._cur.append(np.array([p2]))

        def _closePath(self):
            z = np.concatenate(self._cur)
            if len(z) > 1 and abs(z[-1] - z[0]) < 1e-9:
                z = z[:-1]
            self.contours.append(z)
            self._cur = []

        _endPath = _closePath

    return Flatten


def glyph_outline(package: str, char: str, u, tags=None, per_segment: int = 64, samples: int = SAMPLES) -> np.ndarray:
    """Glyph ``char`` of ``package`` at normalised axis position ``u`` (one value per axis of
    :data:`FONT_AXES`, or of ``tags`` among them; other axes at their defaults), as a dense closed
    polyline in em units (y up), positively oriented and resampled by arc length. Raises
    ValueError unless the glyph has exactly one contour there."""
    font = load_font(package)
    axes = {t: r for t, r in FONT_AXES[package].items() if tags is None or t in tags}
    loc = {tag: lo + float(x) * (hi - lo) for (tag, (lo, hi)), x in zip(axes.items(), np.atleast_1d(u))}
    gs = font.getGlyphSet(location=loc)
    pen = _flatten_pen(per_segment)(gs)
    gs[font.getBestCmap()[ord(char)]].draw(pen)
    if len(pen.contours) != 1:
        raise ValueError(f"{package} {char!r} at {loc}: {len(pen.contours)} contours, not 1")
    z = pen.contours[0] / font["head"].unitsPerEm
    return resample(orient(z), samples)


def _corner_weights(v: np.ndarray, dims: int) -> np.ndarray:
    """Nominal weights of position v (key box normalised to 0..1) on the keys: bilinear on the
    four corners (0,0), (1,0), (0,1), (1,1) in 2-D; hats on 0, 0.5, 1 in 1-D (linear past them)."""
    if dims == 2:
        a, b = v[:, 0], v[:, 1]
        return np.column_stack([(1 - a) * (1 - b), a * (1 - b), (1 - a) * b, a * b])
    x = v[:, 0]
    lo = x < 0.5
    t = np.where(lo, 2 * x, 2 * x - 1)
    w = np.zeros((len(x), 3))
    w[lo, 0], w[lo, 1] = 1 - t[lo], t[lo]
    w[~lo, 1], w[~lo, 2] = 1 - t[~lo], t[~lo]
    return w


def font_case(name, split, src, tgt, seed, frames=FRAMES, turn=False, key_box=(0.0, 1.0), reach=0.45, tags=None,
              positions=None):
    """A font case. ``src``/``tgt`` are (package, char); both packages must have the same number
    of axes in :data:`FONT_AXES`, or ``tags`` names the axes used (positions are matched in
    normalised axis coordinates).

    Keys sit at the corners of ``key_box`` (per axis, normalised; 3 keys at lo, mid, hi for one
    axis); frames follow ``0.5 + reach * sin(...)`` per axis, so with an inner ``key_box`` and a
    larger ``reach`` the frames leave the keys' box (real extrapolation by the font).
    ``positions`` (F, axes), normalised, replaces the path (for tests)."""
    axes_of = lambda p: [t for t in FONT_AXES[p] if tags is None or t in tags]  # noqa: E731
    dims = len(axes_of(src[0]))
    if len(axes_of(tgt[0])) != dims:
        raise ValueError(f"{name}: {src[0]} and {tgt[0]} have different axis counts")
    lo, hi = key_box
    if dims == 2:
        key_u = [np.array([x, y]) for y in (lo, hi) for x in (lo, hi)]
    else:
        key_u = [np.array([x]) for x in (lo, (lo + hi) / 2, hi)]
    rng = np.random.default_rng(seed)
    tau = np.linspace(0, 1, frames)[:, None]
    u = 0.5 + reach * np.sin(2 * np.pi * rng.uniform(0.6, 1.4, dims) * tau + rng.uniform(0, 2 * np.pi, dims))
    if positions is not None:
        u = np.asarray(positions, dtype=float).reshape(-1, dims)
    # a fixed centre per glyph (the mean of its keys' centroids), so the rotation turns about the glyph
    a_keys = [glyph_outline(*src, k, tags) for k in key_u]
    b_keys = [glyph_outline(*tgt, k, tags) for k in key_u]
    ca, cb = np.mean([k.mean() for k in a_keys]), np.mean([k.mean() for k in b_keys])
    a_keys, b_keys = [k - ca for k in a_keys], [k - cb for k in b_keys]
    poses = ((glyph_outline(*src, x, tags) - ca, glyph_outline(*tgt, x, tags) - cb) for x in u)
    weights = _corner_weights((u - lo) / (hi - lo), dims)
    axes = "x".join(axes_of(src[0]))
    same = src[0] == tgt[0]
    note = (f"{src[0]} {src[1]!r} -> {'' if same else tgt[0] + ' '}{tgt[1]!r}, {axes}, {len(key_u)} keys"
            + (", frames past the keys" if reach > 0.5 * (hi - lo) else "") + (", full turn" if turn else ""))
    return _sequence(name, "font", split, note, a_keys, b_keys, poses, weights, seed + 1000, turn, size=0.7)


FONT_CASES = [
    # name, split, source, target, seed, options
    ("font rf S->Z", "tune", ("roboto-flex", "S"), ("roboto-flex", "Z"), 11, {}),
    ("font rec s->c", "tune", ("recursive", "s"), ("recursive", "c"), 12, {}),
    ("font nun n->h", "tune", ("nunito", "n"), ("nunito", "h"), 13, {"turn": True}),
    ("font os C->G", "tune", ("open-sans", "C"), ("open-sans", "G"), 14, {}),
    ("font rf->os S", "tune", ("roboto-flex", "S"), ("open-sans", "S"), 15, {}),
    ("font rf M->W past keys", "tune", ("roboto-flex", "M"), ("roboto-flex", "W"), 16,
     {"key_box": (0.2, 0.8), "reach": 0.45}),
    ("font rf n->h", "report", ("roboto-flex", "n"), ("roboto-flex", "h"), 21, {}),
    ("font rec S->C", "report", ("recursive", "S"), ("recursive", "C"), 22, {}),
    ("font nun S->J", "report", ("nunito", "S"), ("nunito", "J"), 23, {}),
    ("font os s->z", "report", ("open-sans", "s"), ("open-sans", "z"), 24, {"turn": True}),
    ("font nun->rf c", "report", ("nunito", "c"), ("roboto-flex", "c"), 25, {"tags": ("wght",)}),
    ("font os L->Z past keys", "report", ("open-sans", "L"), ("open-sans", "Z"), 26,
     {"key_box": (0.2, 0.8), "reach": 0.45}),
]


def font_cases(frames: int = FRAMES, download: bool = True, want=None) -> list[Case]:
    """The font cases (empty, with a warning, when the fonts are not cached and cannot be fetched);
    ``want(name, split)`` filters them before they are built."""
    chosen = [c for c in FONT_CASES if want is None or want(c[0], c[1])]
    if not chosen:
        return []
    if not (download and fetch_fonts()) and not all(font_file(p) for p in FONT_FILES):
        if not download:
            warnings.warn("bench fonts not cached (bench/.cache); font cases left out")
        return []
    return [font_case(name, split, src, tgt, seed, frames, **opts) for name, split, src, tgt, seed, opts in chosen]


# --------------------------------------------------------------------------- uneven correspondence

def warp(u: np.ndarray, amplitude: float, m: int, phase: float) -> np.ndarray:
    """A monotone re-parametrisation of the circle: ``u + a sin(2 pi m u + p) / (2 pi m)``
    (point spacing varies by 1 -+ a)."""
    return u + amplitude * np.sin(2 * np.pi * m * u + phase) / (2 * np.pi * m)


def _character(rng, keys, deformation, harmonics=(2, 3, 4, 5)):
    base = [(k, rng.uniform(0.02, 0.08), rng.uniform(0, 2 * np.pi)) for k in harmonics]
    out = []
    for _ in range(keys):
        h = [(k, a + rng.uniform(-deformation, deformation) / k, p + rng.uniform(-0.5, 0.5)) for k, a, p in base]
        out.append(blob(h, aspect=rng.uniform(0.75, 1.3)))
    return out


def uneven_case(name, split, seed, keys=3, frames=FRAMES, turn=False, overshoot=0.0, deformation=0.2,
                weights=None):
    """Blob keys, each sampled at its own warped parameter; frames and truths the point-by-point
    blends (in that correspondence) along a smooth weight path (or the given ``weights``, (F, K))."""
    rng = np.random.default_rng(seed)
    src_dense = _character(rng, keys, deformation)
    tgt_dense = _character(rng, keys, deformation)
    tgt_dense = [z * (1.1 + 0.15j) + 0.1 for z in tgt_dense]  # another size and an offset
    u = np.arange(SAMPLES) / SAMPLES
    warps = [warp(u, rng.uniform(0.3, 0.6), int(rng.integers(1, 4)), rng.uniform(0, 2 * np.pi)) for _ in range(keys)]
    src = [resample_at(z, f) for z, f in zip(src_dense, warps)]
    tgt = [resample_at(z, f) for z, f in zip(tgt_dense, warps)]
    w = weight_path(frames, keys, rng, overshoot=overshoot)
    if weights is not None:
        w = np.asarray(weights, dtype=float)
    poses = ((sum(wi * k for wi, k in zip(row, src)), sum(wi * k for wi, k in zip(row, tgt))) for row in w)
    note = f"{keys} keys, uneven spacing per key" + (f", weights down to {-overshoot / keys:.2f}" if overshoot else "") \
        + (", full turn" if turn else "")
    return _sequence(name, "uneven", split, note, src, tgt, poses, w, seed + 1000, turn, size=1.5)


UNEVEN_CASES = [
    ("uneven 3 keys", "tune", 31, {}),
    ("uneven 4 keys", "tune", 32, {"keys": 4}),
    ("uneven 3 keys overshoot, turn", "tune", 33, {"overshoot": 0.3, "turn": True}),
    ("uneven 3 keys B", "report", 41, {}),
    ("uneven 4 keys B, turn", "report", 42, {"keys": 4, "turn": True}),
    ("uneven 4 keys overshoot", "report", 43, {"keys": 4, "overshoot": 0.3}),
]


# --------------------------------------------------------------------------- articulated

def _ellipse(a: float, b: float):
    return lambda t: a * b / np.sqrt((b * np.cos(t)) ** 2 + (a * np.sin(t)) ** 2)


def articulated_case(name, split, seed, limbs=5, keys=4, frames=FRAMES, turn=False, spread=18.0, weights=None):
    """A near-symmetric body posed by limb angles (interpolated between key poses, not blended)
    and an asymmetric target driven by the same angles.

    ``limbs=5``: five limbs about 72 degrees apart, nearly equal lengths, on a round body;
    ``limbs=2``: two limbs 180 degrees apart on an ellipse. Each key moves each limb by up to
    ``spread`` degrees. ``weights`` (F, K) replaces the smooth path of angle weights."""
    rng = np.random.default_rng(seed)
    if limbs == 5:
        rest = np.radians(90 + 72 * np.arange(5) + rng.uniform(-2, 2, 5))
        src_len, src_w, src_base = 0.7 + rng.uniform(-0.03, 0.03, 5), 0.3, None
        tgt_len = np.array([1.3, 0.35, 0.9, 0.5, 0.7])
        tgt_w = np.array([0.22, 0.4, 0.3, 0.35, 0.25])
        tgt_base = lambda t: 1 + 0.15 * np.cos(t - 0.7) + 0.05 * np.cos(2 * t)  # noqa: E731
    elif limbs == 2:
        rest = np.radians([0 + rng.uniform(-2, 2), 180 + rng.uniform(-2, 2)])
        src_len, src_w, src_base = 0.5 + rng.uniform(-0.02, 0.02, 2), 0.3, _ellipse(1.0, 0.7)
        tgt_len, tgt_w = np.array([1.1, 0.3]), np.array([0.2, 0.45])
        ell = _ellipse(1.0, 0.75)
        tgt_base = lambda t: ell(t) * (1 + 0.2 * np.cos(t - 1.2))  # noqa: E731  an egg, off axis
    else:
        raise ValueError("limbs must be 5 or 2")
    key_angles = [rest + np.radians(rng.uniform(-spread, spread, limbs)) for _ in range(keys)]

    def src_at(ang):
        return limbs_outline(ang, src_len, n=SAMPLES, width=src_w, base=src_base)

    def tgt_at(ang):
        return limbs_outline(ang, tgt_len, n=SAMPLES, width=tgt_w, base=tgt_base) * (1 + 0.1j)

    w = weight_path(frames, keys, rng)
    if weights is not None:
        w = np.asarray(weights, dtype=float)
    poses = ((src_at(a), tgt_at(a)) for a in (w @ np.array(key_angles)))
    note = (f"{limbs} limbs, {keys} key poses, angles interpolated" + (", full turn" if turn else ""))
    return _sequence(name, "articulated", split, note, [src_at(a) for a in key_angles],
                     [tgt_at(a) for a in key_angles], poses, w, seed + 1000, turn, size=2.0)


ARTICULATED_CASES = [
    ("star5 A", "tune", 51, {}),
    ("star5 B, turn", "tune", 52, {"turn": True}),
    ("ellipse2 A", "tune", 53, {"limbs": 2, "keys": 3}),
    ("star5 C", "report", 61, {"keys": 3}),
    ("star5 D, turn", "report", 62, {"turn": True}),
    ("ellipse2 B, turn", "report", 63, {"limbs": 2, "keys": 3, "turn": True}),
]


# --------------------------------------------------------------------------- all

def all_cases(kinds=None, split: str | None = None, names=None, frames: int = FRAMES,
              download: bool = True) -> list[Case]:
    """The benchmark cases, filtered.

    Parameters
    ----------
    kinds : iterable of str, optional
        Any of :data:`KINDS` (default all).
    split : {"tune", "report", None}
        None or ``"all"``: both.
    names : iterable of str, optional
        Keep cases whose name contains any of these substrings.
    download : bool
        Fetch the fonts with npm when they are not cached.
    """
    kinds = tuple(kinds or KINDS)
    unknown = set(kinds) - set(KINDS)
    if unknown:
        raise ValueError(f"unknown kind(s) {sorted(unknown)}; known: {KINDS}")
    want = lambda n, s: ((split in (None, "all") or s == split)  # noqa: E731
                         and (not names or any(x in n for x in names)))
    out: list[Case] = []
    if "font" in kinds:
        out += font_cases(frames, download, want)
    if "uneven" in kinds:
        out += [uneven_case(n, s, seed, frames=frames, **o) for n, s, seed, o in UNEVEN_CASES if want(n, s)]
    if "articulated" in kinds:
        out += [articulated_case(n, s, seed, frames=frames, **o) for n, s, seed, o in ARTICULATED_CASES
                if want(n, s)]
    return out
