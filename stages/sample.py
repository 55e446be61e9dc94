"""``sample``: every contour resampled by arc length into N points."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from svgretarget.config import KeyFrames, option
from svgretarget.core.contour import arc_fraction, degenerate_reason, orient, resample, signed_area
from svgretarget.core.fourier import descriptors
from svgretarget.core.register import align_similarity
from svgretarget.errors import InputError, NoUsableFrames
from svgretarget.io.drawing import Drawing, Part
from svgretarget.io.svgread import match_labels
from svgretarget.pipeline import Job, PartLayout


@dataclass(frozen=True)
class SampleConfig:
    samples: int = option(256, "points per contour (N), equally spaced in arc length", min=8)


def _where(d) -> str:
    return f"{d.source}: layer {d.label!r}" if d.source else f"layer {d.label!r}"


def _outlines(drawing, names) -> list[tuple[tuple[str, int], np.ndarray]]:
    """The closed outlines that drive the capture, ``((part label, index in part), points)``."""
    if getattr(drawing, "pixels", None) is not None:
        raise InputError(f"{drawing.where}: a raster frame, not traced: put the trace stage after load")
    parts = drawing.parts
    if names:
        missing = [n for n in names if n not in {p.label for p in parts}]
        if missing:
            labels = ", ".join(p.label for p in drawing.parts)
            raise InputError(f"{_where(drawing)}: no part {missing[0]!r} (source.parts); parts: {labels}")
        parts = [p for p in parts if p.label in names]
    out = []
    for p in parts:
        for j, (z, closed) in enumerate(zip(p.contours, p.closed)):
            if not closed:
                continue
            why = degenerate_reason(z)
            if why:
                raise InputError(f"{_where(drawing)}, part {p.label!r}: cannot use the outline: {why}")
            out.append(((p.label, j), orient(z)))
    if not out:
        raise InputError(f"{_where(drawing)}: no closed outline to capture the motion from")
    return out


def leading_outlines(drawing, names) -> list[tuple[tuple[str, int], np.ndarray]]:
    """:func:`_outlines` of the reference drawing (the first key), the largest first: the
    similarity is searched on it first."""
    ref = _outlines(drawing, names)
    main = int(np.argmax([abs(float(signed_area(z))) for _, z in ref]))
    return [ref[main]] + ref[:main] + ref[main + 1:]


def key_samples(ref, keys, names, n: int) -> np.ndarray:
    """Every key's closed outlines in the reference's order (``ref``: :func:`leading_outlines`
    of ``keys[0]``), each resampled to ``n`` points: shape (K, P, n)."""
    return np.stack([[resample(z, n) for z in _match(ref, _outlines(d, names), d, keys[0])] for d in keys])


def _match(reference, other, drawing, ref_drawing) -> list[np.ndarray]:
    """``other``'s outlines in ``reference``'s order: by part label when unique and alike, else order."""
    if len(other) != len(reference):
        raise InputError(f"{_where(drawing)} has {len(other)} closed source outlines, "
                         f"{_where(ref_drawing)} has {len(reference)}")
    order = match_labels([k for k, _ in reference], [k for k, _ in other])
    return [other[i][1] for i in order]


def _pair_parts(keys) -> list[list]:
    """Parts of one character in each key, paired by label when unique and alike, else by order."""
    first = keys[0].parts
    labels = [p.label for p in first]
    out = []
    for d in keys:
        if len(d.parts) != len(first):
            raise InputError(f"{_where(d)} has {len(d.parts)} parts, {_where(keys[0])} has {len(first)}: "
                             "every key needs the same parts")
        out.append([d.parts[i] for i in match_labels(labels, [p.label for p in d.parts])])
    return out


def key_alignment(src: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The similarity of each key frame onto the first, from its main outline's samples
    ``src[:, 0]`` (K, P, N): ``(scale, translation)``, each (K,)
    (:func:`~svgretarget.core.register.align_similarity`)."""
    return align_similarity(descriptors(src[:, 0]))


def moved(d, scale: complex, translation: complex):
    """The drawing ``d`` with every part moved by ``z -> scale * z + translation`` (a stroke's
    width scaled with it)."""
    if scale == 1 and translation == 0:
        return d
    parts = []
    for p in d.parts:
        style = tuple((k, _scaled_width(v, abs(scale)) if k == "stroke-width" else v) for k, v in p.style)
        parts.append(Part(p.label, tuple(scale * np.asarray(z) + translation for z in p.contours),
                          tuple(p.closed), style, p.nodes))
    return Drawing(d.label, tuple(parts), d.source, d.error, d.left_out)  # d may be a DeferredDrawing


def _scaled_width(value: str, factor: float) -> str:
    try:
        return f"{float(value) * factor:.6g}"
    except ValueError:  # a width with units: left as drawn
        return value


def _closed_loop(z: np.ndarray, closed: bool) -> np.ndarray:
    # an open path is traced out and back so that it closes; output cuts it open again
    return z if closed else np.concatenate([z, z[-2:0:-1]])


def _node_params(z: np.ndarray, loop: np.ndarray, closed: bool, nodes) -> tuple[np.ndarray, np.ndarray]:
    """The drawn nodes of contour ``z`` on its sampled loop (as :func:`_closed_loop` of
    :func:`orient` made it): their parameters ``u`` in turns (sample ``j`` of ``N`` is at
    ``j / N``), sorted, and the turn of the tangent at each (degrees)."""
    m = z.shape[0]
    index, turn = np.asarray(nodes.index, dtype=int), np.asarray(nodes.turn, dtype=float)
    if closed:
        if signed_area(z) < 0:  # orient ran the points backwards, from the same start
            index = (m - index) % m
    else:  # the ends are corners; the way back has the same nodes, mirrored
        ends = {0, m - 1}
        inner = [(i, t) for i, t in zip(index, turn) if i not in ends]
        index = np.array([0, m - 1] + [i for i, _ in inner] + [2 * (m - 1) - i for i, _ in inner], dtype=int)
        turn = np.array([180.0, 180.0] + [t for _, t in inner] * 2)
    u = arc_fraction(loop)[index]
    order = np.argsort(u, kind="stable")
    return u[order], turn[order]


class Sample:
    """Resample the source's driving outline and every target contour into N points."""

    name = "sample"
    streams = True  # a map over frames: the runner may give it a batch at a time
    Config = SampleConfig
    requires = ("source_keys", "target_keys", "frames")
    provides = ("source_samples", "frame_samples", "target_samples", "target_layout", "target_nodes",
                "frame_numbers", "frame_labels", "skipped", "source_keys")  # key frames aligned

    def __init__(self, config: SampleConfig):
        self.config = config

    def __call__(self, job: Job) -> Job:
        n = self.config.samples
        job = self._target(job, n)
        return job if job.source_keys is None else self._source(job, n)

    def _source(self, job: Job, n: int) -> Job:
        names = job.spec.source.parts
        keys = job.source_keys.layers
        ref = leading_outlines(keys[0], names)
        src = key_samples(ref, keys, names, n)
        if isinstance(job.spec.source.keys, KeyFrames) and job.spec.source.keys.align:
            scale, move = key_alignment(src)
            src = scale[:, None, None] * src + move[:, None, None]
            job = dataclasses.replace(job, source_keys=dataclasses.replace(
                job.source_keys, layers=tuple(moved(d, s, t) for d, s, t in zip(keys, scale, move))))
        samples, numbers, labels, skipped = [], [], [], []
        before, after = job.context  # frames around the batch's own: read for their neighbours' sake
        own = range(before, len(job.frames) - after)
        for i, d in enumerate(job.frames):
            try:
                if d.error:
                    raise InputError(d.error)
                # resampled at once: a frame's dense outline is not kept once it has been read
                samples.append([resample(z, n) for z in _match(ref, _outlines(d, names), d, keys[0])])
                numbers.append(job.frame_offset + i + 1)
                labels.append(d.label)
            except InputError as exc:
                if not job.spec.skip_bad_frames:
                    raise
                if i in own:  # a context frame is its own batch's to report
                    skipped.append((d.label, str(exc)))
            job.tick("sample", i + 1, len(job.frames))
        if not any(job.frame_offset + own.start < n <= job.frame_offset + own.stop for n in numbers):
            raise NoUsableFrames(f"{job.spec.source.frames}: no usable frames", tuple(skipped))
        frames = np.array(samples)
        return dataclasses.replace(job, source_samples=src, frame_samples=frames,
                                   frame_numbers=tuple(numbers), frame_labels=tuple(labels),
                                   skipped=tuple(skipped))

    def _target(self, job: Job, n: int) -> Job:
        paired = _pair_parts(job.target_keys.layers)
        layout = []
        for j, part in enumerate(paired[0]):
            for d, parts in zip(job.target_keys.layers, paired):
                if len(parts[j].contours) != len(part.contours) or parts[j].closed != part.closed:
                    raise InputError(f"{_where(d)}, part {parts[j].label!r}: has {len(parts[j].contours)} "
                                     f"subpaths, in {_where(job.target_keys.layers[0])} it has "
                                     f"{len(part.contours)}: every key needs the same subpaths")
            flips = tuple(bool(c and signed_area(z) < 0) for z, c in zip(part.contours, part.closed))
            layout.append(PartLayout(part.label, part.style, part.closed, flips))
        tgt = np.empty((len(paired), sum(len(p.contours) for p in paired[0]), n), dtype=complex)
        nodes = []
        for k, (d, parts) in enumerate(zip(job.target_keys.layers, paired)):
            c = 0
            nodes.append([])
            for part in parts:
                drawn = getattr(part, "nodes", ()) or (None,) * len(part.contours)
                for z, closed, at in zip(part.contours, part.closed, drawn):
                    why = degenerate_reason(z) if closed else (None if np.ptp(np.abs(z - z[0])) > 0 else "zero length")
                    if why:
                        raise InputError(f"{_where(d)}, part {part.label!r}: cannot use the outline: {why}")
                    loop = _closed_loop(orient(z) if closed else z, closed)
                    tgt[k, c] = resample(loop, n)
                    nodes[k].append(None if at is None else _node_params(z, loop, closed, at))
                    c += 1
        known = all(x is not None for key in nodes for x in key)
        return dataclasses.replace(job, target_samples=tgt, target_layout=tuple(layout),
                                   target_nodes=tuple(tuple(key) for key in nodes) if known else None)
