"""``svgretarget keys``: suggest the key poses of a clip, and write the file the artist draws them in.

The frames are read through the frame reader the ``load`` stage uses (layered file, folder or
glob), resampled like the ``sample`` stage does, and the keys are chosen by
:mod:`svgretarget.core.keyposes`. The file has one Inkscape layer per chosen pose; each holds the
source pose as a locked, faded guide sublayer, and an empty sublayer to draw the target in. The
guides are the chosen frames aligned to the first (rotation, scale and translation), as the job's
``source.keys: {frames: [...]}`` aligns them, and the search scores key sets aligned so.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from xml.sax.saxutils import quoteattr

import numpy as np

from .core import keyposes
from .core.contour import resample
from .core.fourier import descriptors
from .errors import InputError
from .io import manifest
from .io.svgout import path_data

#: Opacity of the guide (the source pose) in the key-pose file.
GUIDE_OPACITY = 0.35


def read_frames(spec: str, search_samples: int = 64, report_samples: int = 128, include_hidden: bool = True,
                skip_bad: bool = False):
    """The frames' descriptors at two sample counts and their labels, the frames read one at a
    time (``(search (F, P, n1), report (F, P, n2), labels, frame numbers, page, skipped)``)."""
    from .io.frames import open_frames
    from .stages.sample import _match, _outlines, leading_outlines
    from .stages.trace import TraceConfig, TracedFrames

    # any frames input, raster too (traced with the trace stage's default settings)
    frames = TracedFrames(open_frames(spec, include_hidden, tolerant=skip_bad), TraceConfig().settings())
    search, report, labels, numbers, skipped = [], [], [], [], []
    ref = ref_drawing = None
    for i, d in enumerate(frames):
        try:
            if d.error:
                raise InputError(d.error)
            if ref is None:
                ref = leading_outlines(d, None)
                ref_drawing = d
            outlines = _match(ref, _outlines(d, None), d, ref_drawing)
        except InputError as exc:
            if not skip_bad:
                raise
            skipped.append((d.label, str(exc)))
            continue
        search.append([resample(z, search_samples) for z in outlines])
        report.append([resample(z, report_samples) for z in outlines])
        labels.append(d.label)
        numbers.append(i + 1)
    if not search:
        raise InputError(f"{spec}: no usable frames")
    return (descriptors(np.array(search)), descriptors(np.array(report)), labels, numbers, frames.page,
            tuple(skipped), frames)


@dataclass(frozen=True)
class KeySuggestion:
    """The keys chosen for ``k`` keys, and the error table for ``k - 2 .. k + 2``."""

    k: int
    method: str
    frames: tuple  # chosen frame numbers (1-based, in the sequence)
    labels: tuple
    table: tuple  # ErrorRow per key count, frames as frame numbers


#: Frames the search scores key sets on, at most: spread evenly over a longer clip. Each candidate
#: set is fitted to every searched frame, so the search costs in proportion to them.
SEARCH_FRAMES = 240


def suggest(spec: str, k: int, method: str = "greedy", samples: int = 64, candidates: int | None = 48,
            skip_bad: bool = False, search_frames: int = SEARCH_FRAMES):
    """Choose ``k`` key frames of the frames ``spec``; also the error with ``k - 2 .. k + 2`` keys.

    The keys are chosen among, and scored on, at most ``search_frames`` frames spread evenly
    over the clip; the error table is on every frame.

    Returns ``(KeySuggestion, frame source, page, skipped)``.
    """
    if k < 1:
        raise InputError(f"-k: expected at least 1 key, got {k}")
    search, report, labels, numbers, page, skipped, source = read_frames(spec, samples, max(2 * samples, 128),
                                                                         skip_bad=skip_bad)
    f = search.shape[0]
    if k > f:
        raise InputError(f"{spec}: {f} usable frames, cannot choose {k} keys")
    counts = [c for c in range(k - 2, k + 3) if 1 <= c <= f]
    # the frames searched: all, or an even spread (their indices in the clip's usable frames)
    among = np.unique(np.linspace(0, f - 1, min(f, max(search_frames, k))).round().astype(int))
    sel = keyposes.select(search[among], k, method, upto=max(counts), candidates=candidates, counts=counts)
    chosen_sets = {c: tuple(int(among[i]) for i in sel.keys(c)) for c in counts}
    table = []
    for c in counts:
        row = keyposes.error_row(report, chosen_sets[c])
        table.append(keyposes.ErrorRow(c, tuple(numbers[i] for i in row.frames), row.mean, row.p90, row.max))
    chosen = chosen_sets[k]
    return (KeySuggestion(k, method, tuple(numbers[i] for i in chosen), tuple(labels[i] for i in chosen),
                          tuple(table)), source, page, skipped)


def table_lines(s: KeySuggestion) -> list[str]:
    """The error table as text lines, the chosen count marked."""
    out = [f"expected fit error (RMS of the outline's size, %) with {s.method} keys:",
           "  keys   mean    p90    max  frames"]
    for r in s.table:
        mark = ">" if r.count == s.k else " "
        out.append(f"{mark} {r.count:4d} {r.mean:6.3f} {r.p90:6.3f} {r.max:6.3f}  {', '.join(map(str, r.frames))}")
    return out


def _esc(text: str) -> str:
    return quoteattr(str(text))


def key_poses_svg(page, poses: list, suggestion: KeySuggestion, precision: int = 3) -> str:
    """The Inkscape file: a layer per chosen pose (the first shown, the others hidden), each with a
    locked, faded ``guide`` sublayer holding the source pose and an empty ``draw`` sublayer.

    ``poses``: the chosen frames' :class:`~svgretarget.io.drawing.Drawing` objects, in order.
    """
    w, h, vb = page.width, page.height, page.viewbox
    attrs = "".join(f" {n}={_esc(v)}" for n, v in (("width", w), ("height", h), ("viewBox", vb)) if v)
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             '<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" '
             f'xmlns:sodipodi="http://sodipodi.sourceforge.net/DTD/sodipodi-0.dtd"{attrs}>',
             f"  <!-- svgretarget keys: {suggestion.k} key poses chosen by {suggestion.method}; draw the target in "
             "each layer's 'draw' sublayer, over the locked guide -->"]
    for i, (num, label, d) in enumerate(zip(suggestion.frames, suggestion.labels, poses)):
        name = f"key {i + 1}: frame {num}" + (f" ({label})" if label and label != f"frame {num}" else "")
        hidden = ' style="display:none"' if i else ""
        lines.append(f'  <g inkscape:groupmode="layer" id="key-{i + 1}" inkscape:label={_esc(name)}{hidden}>')
        lines.append(f'    <g inkscape:groupmode="layer" id="key-{i + 1}-guide" '
                     f'inkscape:label={_esc(f"guide: source frame {num}")} sodipodi:insensitive="true" '
                     f'style="opacity:{GUIDE_OPACITY}">')
        for j, part in enumerate(d.parts):
            style = ";".join(f"{k}:{v}" for k, v in part.style) or "fill:#888888"
            dd = path_data(part.contours, precision, part.closed)
            lines.append(f'      <path id="key-{i + 1}-guide-{j + 1}" inkscape:label={_esc(part.label)} '
                         f'style={_esc(style)} d="{dd}"/>')
        lines.append("    </g>")
        lines.append(f'    <g inkscape:groupmode="layer" id="key-{i + 1}-draw" '
                     f'inkscape:label={_esc(f"draw: target key {i + 1}")}/>')
        lines.append("  </g>")
    lines.append("</svg>")
    return "\n".join(lines) + "\n"


def key_similarities(poses: list, samples: int = 256) -> tuple[np.ndarray, np.ndarray]:
    """The similarity ``z -> scale * z + translation`` of each chosen frame onto the first, as the
    ``sample`` stage finds it for ``source.keys: {frames: [...]}`` (at its default sample count):
    ``(scale, translation)``, each (K,)."""
    from .stages.sample import key_alignment, key_samples, leading_outlines

    return key_alignment(key_samples(leading_outlines(poses[0], None), poses, None, samples))


def aligned_poses(poses: list, samples: int = 256) -> list:
    """The chosen frames moved onto the first one's orientation and size
    (:func:`key_similarities`): the guide is the key pose the job will use, so the target drawn
    over it is too."""
    from .stages.sample import moved

    scale, move = key_similarities(poses, samples)
    return [moved(d, s, t) for d, s, t in zip(poses, scale, move)]


def write_key_poses(out: str, suggestion: KeySuggestion, source, page, force: bool = False,
                    align: bool = True) -> str:
    """Write the key-pose file (manifest, seal and overwrite rules as for every output); the
    chosen frames are read again, one at a time, and with ``align`` moved onto the first one's
    orientation and size (:func:`aligned_poses`)."""
    path = check_output(out, force)
    wanted = {n: i for i, n in enumerate(suggestion.frames)}
    poses: list = [None] * len(wanted)
    for i, d in enumerate(source):
        if i + 1 in wanted:
            poses[wanted[i + 1]] = d
    from .io.drawing import Page

    text = key_poses_svg(page or Page(), aligned_poses(poses) if align else poses, suggestion)
    manifest.write_file(path, text, force, seal=True)
    return path


def check_output(out: str, force: bool = False) -> str:
    """The key-pose file's absolute path, once it is sure it may be written (a file name, not a
    file svgretarget did not write unless ``force``): checked before the search."""
    path = os.path.abspath(out)
    if os.path.isdir(path):
        raise InputError(f"-o: {out} is a folder, expected a file name")
    manifest.check([path], force)
    return path
