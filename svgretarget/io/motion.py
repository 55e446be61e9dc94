"""The captured motion as a versioned JSON file, so that capture and retarget can run apart.

Floats are written with ``repr`` (JSON's own), which reads back to the same bits: applying a saved
motion gives the same bytes as retargeting straight after capture.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from .. import __version__
from ..core.weights import Fit
from ..errors import InputError
from .svgout import atomic_write
from .svgread import Page

FORMAT = "svgretarget-motion"
VERSION = 1


@dataclass(frozen=True)
class Motion:
    """A captured motion: the fit, and what an output needs to know about the source frames."""

    fit: Fit
    keys: tuple  # source key labels
    frame_labels: tuple
    frame_numbers: tuple  # 1-based source frame numbers
    page: Page
    digest: str  # of the capture's inputs and options
    samples: int


def _pair(c: complex) -> list[float]:
    return [float(c.real), float(c.imag)]


def _per_key(row: np.ndarray):
    return _pair(row[0]) if np.all(row == row[0]) else [_pair(c) for c in row]


def _frame(m: Motion, i: int) -> dict:
    fit = m.fit
    return {
        "label": m.frame_labels[i],
        "number": int(m.frame_numbers[i]),
        "scale": _per_key(fit.scale[i]),
        "translation": _per_key(fit.translation[i]),
        "weights": [[float(x) for x in band] for band in fit.weights[i]],
        "error": float(fit.error[i]) if fit.error.size else None,
        # how far the chosen reading is ahead of its best rival (null: no rival was fitted)
        "margin": float(fit.margin[i]) if fit.margin.size and np.isfinite(fit.margin[i]) else None,
    }


def json_pieces(m: Motion):
    """The motion file's text in pieces, a frame at a time: a long motion is never one string
    (nor one tree of Python floats). The pieces join to ``json.dumps(doc, indent=1)``."""
    fit = m.fit
    doc = {
        "format": FORMAT,
        "version": VERSION,
        "tool": f"svgretarget {__version__}",
        "inputs": m.digest,
        "samples": m.samples,
        "keys": list(m.keys),
        "band_edges": [int(e) for e in fit.band_edges],
        "page": {"width": m.page.width, "height": m.page.height, "viewBox": m.page.viewbox},
        "frames": [],
    }
    count = fit.weights.shape[0]
    head = json.dumps(doc, indent=1)
    if not count:
        yield head + "\n"
        return
    yield head[: -len("[]\n}")] + "[\n"
    for i in range(count):
        # a frame two levels down: json's indent=1, each line pushed in by two
        text = "  " + json.dumps(_frame(m, i), indent=1).replace("\n", "\n  ")
        yield text + (",\n" if i + 1 < count else "\n")
    yield " ]\n}\n"


def to_json(m: Motion) -> str:
    return "".join(json_pieces(m))


def save(path: str, m: Motion) -> None:
    atomic_write(path, json_pieces(m))


def _complex_rows(value, k: int, where: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape == (2,):
        arr = np.tile(arr, (k, 1))
    if arr.shape != (k, 2):
        raise ValueError(f"{where}: expected [re, im] or {k} of them")
    return arr[:, 0] + 1j * arr[:, 1]


def load(path: str) -> Motion:
    """Read a motion file; a wrong or newer format is an :class:`InputError` naming the file."""
    try:
        with open(path, encoding="utf-8") as fh:
            doc = json.load(fh)
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: cannot read: {exc}") from None
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}:{exc.lineno}:{exc.colno}: not a motion file (bad JSON: {exc.msg})") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise InputError(f"{path}: not an svgretarget motion file (no \"format\": \"{FORMAT}\")")
    if doc.get("version") != VERSION:
        raise InputError(f"{path}: motion format version {doc.get('version')!r}; this svgretarget "
                         f"reads version {VERSION}")
    try:
        keys = tuple(str(k) for k in doc["keys"])
        k = len(keys)
        edges = tuple(int(e) for e in doc["band_edges"])
        frames = doc["frames"]
        if not frames:
            raise ValueError("no frames")
        w = np.array([f["weights"] for f in frames], dtype=float)
        if w.shape[1:] != (len(edges), k):
            raise ValueError(f"weights must be {len(edges)} bands of {k} keys")
        scale = np.stack([_complex_rows(f["scale"], k, f"frames[{i}].scale") for i, f in enumerate(frames)])
        trans = np.stack([_complex_rows(f["translation"], k, f"frames[{i}].translation")
                          for i, f in enumerate(frames)])
        err = np.array([f.get("error") or 0.0 for f in frames], dtype=float)
        margin = np.array([np.inf if f.get("margin") is None else f["margin"] for f in frames], dtype=float)
        if not (np.all(np.isfinite(w)) and np.all(np.isfinite(scale)) and np.all(np.isfinite(trans))):
            raise ValueError("NaN or infinite numbers")
        page = doc.get("page") or {}
        fit = Fit(w, edges, scale, trans, np.zeros(scale.shape), err, margin=margin)
        return Motion(fit, keys, tuple(str(f["label"]) for f in frames),
                      tuple(int(f["number"]) for f in frames),
                      Page(page.get("width"), page.get("height"), page.get("viewBox")),
                      str(doc.get("inputs", "")), int(doc["samples"]))
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(f"{path}: malformed motion file: {exc}") from None
