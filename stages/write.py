"""``write``: writes the frames, the animations (SMIL and Lottie), the layered file, the motion and
the review renders (PNG frames, a video) a job asks for."""

from __future__ import annotations

import collections
import contextlib
import dataclasses
import os
import tempfile
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from svgretarget import __version__, output_kinds
from svgretarget.config import option
from svgretarget.errors import InputError
from svgretarget.io import manifest, motion
from svgretarget.io.lottieout import KeyframeStore, closing_keyframes, keyframes, lottie_pieces
from svgretarget.io.svgout import (FrameTemplate, LayerTemplate, animation_pieces, atomic_write, layered_shell,
                                   frames_path_data, metadata, path_data)
from svgretarget.outputs import (first_knots, fitted_curves, frame_ids, motion_of, output_digest_of, output_parts,
                                 plan_knots, same_knots)
from svgretarget.pipeline import BATCH, KEPT_FOR_SINK, ROW_FIELDS, Job, StageRegistry, row_batches


@dataclass(frozen=True)
class WriteConfig:
    curves: Literal["bezier", "polyline"] = option("bezier", "cubic Béziers fitted from the Fourier "
                                                             "series, or the sampled polygons")
    tolerance: float = option(0.1, "largest deviation of the Béziers from the retargeted outline, in user units",
                              more="segments are split until every frame is within it", min=1e-6)
    corner: float = option(25.0, "a target key node whose tangent turns by more than this (degrees) stays a corner",
                           more="as a cusp node; the others are smooth", min=0.0, max=180.0)
    precision: int = option(3, "decimal places of coordinates", min=0, max=12)
    interpolate: bool = option(False, "tween the animations (SMIL and Lottie) linearly between frames "
                                      "instead of holding each for 1/fps s")


@dataclass
class _Pending:
    """What the write stage holds between batches: the retargeted rows, on disk, and the
    Béziers' knots so far (per contour)."""

    store: Any  # a temporary binary file of complex rows
    fits: Any = None  # a temporary binary file of each batch's Béziers, per contour
    shape: tuple = ()  # of one frame's row
    rows: int = 0
    knots: list | None = None
    # per batch: (start, stop, [(offset, shape, knots)] per contour or None for polygons,
    # (offset, size) of its path data in ``data`` or None)
    batches: list = dataclasses.field(default_factory=list)
    data: Any = None  # a temporary binary file of path data formatted where batches were computed

    def read(self, start: int, stop: int) -> np.ndarray:
        size = int(np.prod(self.shape))
        self.store.seek(start * size * np.dtype(complex).itemsize)
        return np.fromfile(self.store, dtype=complex, count=(stop - start) * size).reshape((-1,) + self.shape)

    def keep(self, count: int, curves: list | None, knots: list | None, data: list | None) -> None:
        """Keep a batch of ``count`` frames' Béziers, fitted with ``knots``, and its path data
        formatted from them (when given), for the write to take if the knots are still those at
        the end."""
        entries = None
        if curves is not None:
            entries = []
            for ctrl, k in zip(curves, knots):
                self.fits.seek(0, os.SEEK_END)
                entries.append((self.fits.tell(), ctrl.shape, k))
                np.ascontiguousarray(ctrl, dtype=complex).tofile(self.fits)
        span = None
        if data is not None:
            # path data holds no line end: one line per part, frame after frame
            text = "\n".join("\n".join(ds) for ds in data).encode("utf-8")
            self.data.seek(0, os.SEEK_END)
            span = (self.data.tell(), len(text))
            self.data.write(text)
        self.batches.append((self.rows, self.rows + count, entries, span))

    def formatted(self, entries: list | None, span: tuple | None, parts: int) -> list | None:
        """A batch's path data per frame (a list of ``parts`` strings each), if it was formatted
        from the Béziers the final knots give; else None."""
        if span is None or (entries is not None and any(k is not self.knots[c] for c, (_, _, k) in enumerate(entries))):
            return None
        self.data.seek(span[0])
        lines = self.data.read(span[1]).decode("utf-8").split("\n")
        return [lines[i:i + parts] for i in range(0, len(lines), parts)]

    def curves(self, rows: np.ndarray, entries: list) -> list:
        """A batch's Béziers with the final knots: as kept, or fitted again where knots were added
        after it."""
        if entries is None:
            return None
        out = []
        for c, (offset, shape, knots) in enumerate(entries):
            if knots is self.knots[c]:
                self.fits.seek(offset)
                out.append(np.fromfile(self.fits, dtype=complex, count=int(np.prod(shape))).reshape(shape))
            else:
                out.append(fitted_curves(rows[:, c:c + 1], self.knots[c:c + 1])[0])
        return out


@dataclass(frozen=True)
class _Prepared:
    """The part of the write of one batch done where the batch was computed."""

    knots: list | None  # per contour (Béziers; None for polygons)
    curves: list | None  # per contour, control points (F, S, 4)
    data: list  # per frame, each part's path data formatted from ``curves`` (or the polygons)


class Write:
    """Write the frames, the animations (SMIL, Lottie), the layered file and the motion the job asks for.

    It takes the frames in batches (``begin``, ``add`` per batch, ``finish``), so a long
    sequence is never all in memory: the retargeted rows wait in a temporary file until the
    Béziers' knots are known, then every output is written as a stream.
    """

    name = "write"
    Config = WriteConfig
    requires = ("result", "result_desc", "page", "target_layout", "fit")
    provides = ("written",)

    def __init__(self, config: WriteConfig):
        self.config = config

    def __call__(self, job: Job) -> Job:
        state = self.begin(job)
        for part in row_batches(job, BATCH):
            self.add(state, part)
        return self.finish(state, dataclasses.replace(job, **{n: None for n in ROW_FIELDS
                                                              if n not in KEPT_FOR_SINK}))

    def begin(self, job: Job) -> _Pending:
        """Check the output names (before any frame is written) and open the row store."""
        out = job.spec.output
        problems = output_kinds.place_problems(out)
        if problems:
            raise InputError("; ".join(problems))
        if (out.video or out.png) and out.side_by_side and job.spec.source is None:
            raise InputError("output.side_by_side: needs the source frames, which a saved motion does not hold; "
                             "run the whole job (svgretarget run) for side-by-side renders")
        store, fits, data = (tempfile.TemporaryFile(prefix="svgretarget-") for _ in range(3))
        return _Pending(store, fits=fits, data=data)

    def prepare(self, job: Job) -> _Prepared:
        """A batch's knots and Béziers planned from the keys' knots alone (what :meth:`add`
        would find for it as the first batch), and its frames' path data formatted from them.
        Needs only the batch, so the runner calls it where the batch was computed (in a worker,
        when there are several)."""
        layout = job.target_layout
        if self.config.curves == "bezier":
            count = job.result_desc.shape[0]
            knots, curves = plan_knots(job.result_desc, self.config.tolerance, first_knots(job, self.config.corner))
            frames = (output_parts(layout, r, curves=curves) for r in range(count))
        else:
            knots = curves = None
            frames = (output_parts(layout, r, polygons=job.result) for r in range(job.result.shape[0]))
        return _Prepared(knots, curves, frames_path_data(list(frames), self.config.precision))

    def add(self, state: _Pending, job: Job) -> None:
        """Keep a batch's retargeted rows (descriptors for Béziers, else the polygons)."""
        rows = job.result_desc if self.config.curves == "bezier" else job.result
        planned = job.prepared
        data = None if planned is None else planned.data
        curves = None
        if self.config.curves == "bezier":
            if state.knots is None:
                planned = planned if planned is not None else self.prepare(job)
                state.knots, curves, data = planned.knots, planned.curves, planned.data
            else:
                # a contour whose batch, planned alone, came to the knots planned so far has the
                # Béziers that planning on from them gives: the same knots, fitted the same way
                knots, curves = [], []
                for c, k in enumerate(state.knots):
                    if planned is not None and same_knots(planned.knots[c], k):
                        knots.append(k)
                        curves.append(planned.curves[c])
                    else:
                        more, (ctrl,) = plan_knots(rows[:, c:c + 1], self.config.tolerance, [k])
                        knots.append(more[0])
                        curves.append(ctrl)
                        data = None  # formatted from other Béziers
                state.knots = knots
        state.keep(rows.shape[0], curves, state.knots, data)
        state.shape = rows.shape[1:]
        np.ascontiguousarray(rows, dtype=complex).tofile(state.store)
        state.rows += rows.shape[0]

    def finish(self, state: _Pending, job: Job) -> Job:
        """Write every output from the rows kept, then the manifests."""
        try:
            return self._write(state, job)
        finally:
            for fh in (state.store, state.fits, state.data):
                fh.close()

    def _write(self, state: _Pending, job: Job) -> Job:
        out = job.spec.output
        prec = self.config.precision
        count = state.rows
        numbers, labels = frame_ids(job)
        kinds = {k.name: k for k in output_kinds.kinds()}
        planned = kinds["frames"].planned_paths(out, numbers)
        pngs = kinds["png"].planned_paths(out, numbers)
        # checked before the run too; again here, for a file made meanwhile: a refused run changes nothing
        manifest.check(output_kinds.planned_paths(job, numbers), job.spec.force)
        digest = self.digest(job)
        meta = metadata(__version__, digest)
        done = _Written()
        sealed = {k.name: k.sealed for k in kinds.values()}
        complete = False
        try:
            with tempfile.TemporaryDirectory(prefix="svgretarget-") as tmp, contextlib.ExitStack() as files:
                renders = _Renders(job, pngs, tmp) if (out.video or out.png) else None
                first, values, layers, keys = self._frames(state, job, planned, meta, tmp, files, done, renders, sealed)
                if renders and out.video:
                    renders.video.close()
                    done.add(out.video, atomic_write(out.video, renders.video.chunks(), sealed["video"]))
                if out.animation:
                    pieces = animation_pieces(job.page, first, count, out.fps, prec, self.config.interpolate, meta)
                    closing = [p.d for p in first] if self.config.interpolate else None
                    done.add(out.animation, atomic_write(out.animation, _stream_pieces(pieces, values, closing),
                                                         sealed["animation"]))
                if out.layered:
                    head, tail = layered_shell(job.page, meta)
                    done.add(out.layered, atomic_write(out.layered, _stream_pieces([head, 0, tail], [layers]),
                                                       sealed["layered"]))
                if out.lottie:
                    pieces = lottie_pieces(job.page, first, count, out.fps, self.config.interpolate,
                                           f"svgretarget {__version__}", digest)
                    closing = closing_keyframes(first, count, prec) if self.config.interpolate else None
                    done.add(out.lottie, atomic_write(out.lottie, keys.stream(pieces, closing), sealed["lottie"]))
            if out.motion:
                done.add(out.motion, atomic_write(out.motion, motion.json_pieces(motion_of(job)), sealed["motion"]))
            complete = True
        except KeyboardInterrupt as exc:
            exc.written = tuple(done.paths)  # what the command says was kept (svgretarget.commandline)
            raise
        finally:
            # what reached the disk is ours, even if the run stopped half way; our frames of an
            # earlier, longer run go only once this run's frames are all written
            frames_dirs = {os.path.abspath(d) for k, d in output_kinds.places(out) if k.folder}
            for folder, names in done.by_folder.items():
                manifest.record(folder, names, "frame-" if complete and folder in frames_dirs else None, digest)
        return dataclasses.replace(job, written=tuple(done.paths))

    def _frames(self, state, job, planned, meta, tmp, files, done, renders=None, sealed=None):
        """Write the frame files, batch by batch; the animation's values, the layered file's
        layers and the Lottie keyframes go to temporary files. Returns the first frame's parts
        and those files.

        The path data comes formatted from where each batch was computed (:meth:`prepare`), unless
        knots were added after that batch; a thread writes the files (the renames of atomic writes
        wait on the file system) while this one fills in the next frames. The bytes and the order
        of the manifest depend on neither.
        """
        out = job.spec.output
        prec = self.config.precision
        _, labels = frame_ids(job)
        first = template = layer = None
        values: list = []
        layers = files.enter_context(open(os.path.join(tmp, "layers"), "w+", encoding="utf-8")) if out.layered else None
        keys = KeyframeStore(files.enter_context(open(os.path.join(tmp, "lottie"), "w+b"))) if out.lottie else None
        pending: collections.deque = collections.deque()
        with ThreadPoolExecutor(1, thread_name_prefix="svgretarget-write") as pool:
            try:
                for start, stop, entries, span in state.batches:
                    rows = state.read(start, stop)
                    curves = state.curves(rows, entries)
                    kept = state.formatted(entries, span, len(job.target_layout))

                    def parts_of(r):
                        if curves is None:
                            return output_parts(job.target_layout, r, polygons=rows)
                        return output_parts(job.target_layout, r, curves=curves, knots=state.knots)

                    for r in range(rows.shape[0]):
                        i = start + r
                        # the Lottie keyframes and the first frame's templates need the parts;
                        # the other outputs only their path data
                        parts = parts_of(r) if (keys is not None or first is None or kept is None) else None
                        ds = kept[r] if kept is not None else [path_data(p.contours, prec, p.closed) for p in parts]
                        if first is None:
                            first = [dataclasses.replace(p, d=d) for p, d in zip(parts, ds)]
                            template = FrameTemplate(job.page, first, meta)
                            layer = LayerTemplate(first) if layers else None
                            values = [files.enter_context(open(os.path.join(tmp, f"values-{j}"), "w+",
                                                               encoding="utf-8"))
                                      for j in range(len(first))] if out.animation else []
                        text = template.fill(ds) if (out.frames or renders) else None
                        if renders:
                            for path, data in renders.frame(i, text):
                                pending.append((path, pool.submit(atomic_write, path, data, sealed["png"])))
                        if out.frames:
                            pending.append((planned[i], pool.submit(atomic_write, planned[i], text, sealed["frames"])))
                            # take in what is written (a failure stops the run here), and keep
                            # the queue short
                            while pending and (len(pending) > 32 or pending[0][1].done()):
                                done.add(pending[0][0], pending.popleft()[1].result())
                        for fh, d in zip(values, ds):
                            fh.write(d if i == 0 else ";" + d)
                        if layers:
                            layers.write(layer.fill(ds, labels[i], i))
                        if keys:
                            keys.add(keyframes(parts, i, prec, self.config.interpolate))
                        job.tick("write", i + 1, state.rows)
                while pending:
                    done.add(pending[0][0], pending.popleft()[1].result())
            except BaseException:
                for _, fut in pending:  # what has not started will not
                    fut.cancel()
                for path, fut in pending:  # record what reached the disk, then stop
                    if not fut.cancelled() and fut.exception() is None:
                        done.add(path, fut.result())
                raise
        return first, values, layers, keys

    def digest(self, job: Job, registry: StageRegistry | None = None) -> str:
        """The job digest written into every output's metadata (see
        :func:`svgretarget.outputs.output_digest_of`)."""
        return output_digest_of(job, registry)


class _Renders:
    """The review renders of a run: each output frame drawn (source | result when
    ``output.side_by_side``), to PNG files and to the video. The source frames are read again,
    one at a time, in step with the output frames."""

    def __init__(self, job: Job, pngs: list, tmp: str):
        from svgretarget.io import render

        self.render = render
        out = job.spec.output
        self.pngs = pngs
        self.video = render.VideoWriter(out.video, out.fps, tmp) if out.video else None
        self.page = job.page
        self.sources = self._sources(job) if out.side_by_side else None

    @staticmethod
    def _sources(job: Job):
        from svgretarget.io.svgout import OutPart, frame_svg

        numbers, _ = frame_ids(job)
        wanted = set(numbers)
        for i, d in enumerate(job.frames):
            if job.frame_offset + i + 1 in wanted:
                parts = [OutPart(p.label, tuple(np.asarray(z) for z in p.contours), p.style, p.closed)
                         for p in d.parts]
                yield frame_svg(job.page, parts)

    def frame(self, i: int, text: str):
        """``(path, PNG bytes)`` to write for output frame ``i`` (whose SVG is ``text``)."""
        img = self.render.rasterise(text)
        if self.sources is not None:
            img = self.render.side_by_side(self.render.rasterise(next(self.sources)), img)
        if self.video:
            self.video.add(img)
        return [(self.pngs[i], self.render.png_bytes(img))] if self.pngs else []


@dataclass
class _Written:
    """The files a write stage has written, in order, and their digests by folder."""

    paths: list = dataclasses.field(default_factory=list)
    by_folder: dict = dataclasses.field(default_factory=dict)

    def add(self, path: str, sha: str) -> None:
        folder, name = os.path.split(os.path.abspath(path))
        self.by_folder.setdefault(folder, {})[name] = sha
        self.paths.append(path)


def _stream_pieces(pieces: list, files: list, closing: list | None = None):
    """The text of ``pieces`` with slot ``j`` read from ``files[j]`` in blocks (and
    ``";" + closing[j]`` after it, when given)."""
    for p in pieces:
        if not isinstance(p, int):
            yield p
            continue
        fh = files[p]
        fh.seek(0)
        while True:
            block = fh.read(1 << 20)
            if not block:
                break
            yield block
        if closing is not None:
            yield ";" + closing[p]
