"""What a job's results become, for the write stage and for the library and commands alike: the
output parts of each frame, the captured motion, and the digests of capture and outputs."""

from __future__ import annotations

import numpy as np

from .core.curves import Knots, drawn_knots, even_knots, fit, plan_fit
from .io import motion
from .io.provenance import capture_digest, output_digest
from .io.svgout import OutPart
from .pipeline import BATCH, Job, StageRegistry, output_steps, settings, split_capture


def output_parts(layout, frame: int, polygons=None, curves: list | None = None,
                 knots: list | None = None) -> list[OutPart]:
    """The target parts of one output frame, holes turned back and open paths cut open.

    Parameters
    ----------
    layout : tuple of PartLayout
    frame : int
        Row of the frame in ``polygons`` or ``curves``.
    polygons : complex ndarray, shape (F, C, M), optional
        Sampled target contours (written as polygons).
    curves : list over the C contours of complex ndarrays (F, S, 4), optional
        Bézier control points; used when given.
    knots : list over the C contours of Knots, optional
        The curves' knots: each part then has its ``sodipodi:nodetypes``.
    """
    parts = []
    c = 0
    for part in layout:
        contours, types = [], []
        for is_closed, flip in zip(part.closed, part.reversed):
            if curves is None:
                z = polygons[frame, c]
                if not is_closed:  # open paths were traced out and back: the first half is the path
                    z = z[: z.shape[0] // 2 + 1]
                elif flip:  # holes run the way they were drawn, so nonzero filling leaves them open
                    z = z[::-1]
            else:
                z = curves[c][frame]
                if not is_closed:
                    z = z[: z.shape[0] // 2]
                elif flip:
                    z = z[::-1, ::-1]
                if knots is not None:
                    types.append(_nodetypes(knots[c].letters, is_closed, flip))
            contours.append(z)
            c += 1
        parts.append(OutPart(part.label, tuple(contours), part.style, part.closed, nodetypes="".join(types)))
    return parts


def _nodetypes(letters: str, closed: bool, flip: bool) -> str:
    """Inkscape's node types of one subpath (a letter per node of its path data; a closed
    subpath ends on its first node again and repeats its letter), from its knots' letters."""
    if not closed:  # the way out: the knots up to the turn back at 1/2
        return letters[: len(letters) // 2 + 1]
    if flip:  # run backwards from the same start
        letters = letters[0] + letters[:0:-1]
    return letters + letters[0]


def planning_registry(spec, registry: StageRegistry | None = None) -> StageRegistry:
    """The registry to plan a job with: the caller's; else the stage classes the spec's steps were
    validated against (a caller's registry may hold stages registered in code, not installed),
    the installed stages for steps made by hand."""
    if registry is not None:
        return registry
    resolved = {s.use: s.stage for s in spec.pipeline if getattr(s, "stage", None) is not None}
    if not resolved:
        return StageRegistry.installed()
    if len(resolved) < len({s.use for s in spec.pipeline}):
        installed = StageRegistry.installed()
        resolved = {s.use: resolved.get(s.use) or installed.get(s.use) for s in spec.pipeline}
    return StageRegistry(resolved)


def capture_digest_of(spec, registry: StageRegistry | None = None) -> str:
    """Digest of a job's capture: source files and the options of every stage up to the weights.
    ``registry`` says which stages provide the weights (see :func:`planning_registry`)."""
    before, _ = split_capture(spec, planning_registry(spec, registry))
    return capture_digest(spec.source.keys, spec.source.frames,
                          settings(before) + [f"parts={spec.source.parts!r}"])


def frame_ids(job: Job) -> tuple[tuple, tuple]:
    """Source numbers and labels of the captured frames (numbered 1.. when a job set none)."""
    numbers = tuple(job.frame_numbers) or tuple(range(1, job.fit.weights.shape[0] + 1))
    labels = tuple(job.frame_labels) or tuple(f"frame {n}" for n in numbers)
    return numbers, labels


def motion_of(job: Job, registry: StageRegistry | None = None) -> motion.Motion:
    """The captured motion of a job, ready to save (``registry``: see :func:`capture_digest_of`)."""
    numbers, labels = frame_ids(job)
    keys = tuple(d.label for d in job.source_keys.layers) if job.source_keys else job.key_labels
    return motion.Motion(job.fit, keys, labels, numbers, job.page,
                         job.capture_digest or capture_digest_of(job.spec, registry), job.target_desc.shape[-1]
                         if job.target_desc is not None else job.frame_desc.shape[-1])


def first_knots(job: Job, corner: float) -> list[Knots]:
    """Each target contour's knots before any fitting: at the nodes drawn in the target keys
    (see :func:`svgretarget.core.curves.drawn_knots`; ``corner`` in degrees), or four even ones
    where the keys' nodes are not known (targets not read from path data)."""
    closed = [c for part in job.target_layout for c in part.closed]
    nodes, shifts = job.target_nodes, job.target_shifts
    n = job.target_desc.shape[-1] if job.target_desc is not None else job.result_desc.shape[-1]
    if nodes is None or shifts is None:
        return [even_knots(4, not c) for c in closed]
    return [drawn_knots([key[c] for key in nodes], np.asarray(shifts)[:, c], n, corner, not is_closed)
            for c, is_closed in enumerate(closed)]


def plan_knots(desc: np.ndarray, tolerance: float, knots: list[Knots]) -> tuple[list[Knots], list[np.ndarray]]:
    """Each target contour's knots after a batch of frames (F, C, N): ``knots`` with segments
    split where the Béziers of any frame deviate by more than ``tolerance``; and the batch's
    Béziers (F, S, 4) with them. One set of knots per contour for the whole sequence: every
    keyframe of an animated ``d`` has the same commands."""
    done = [plan_fit(desc[:, c], knots[c], tolerance) for c in range(desc.shape[1])]
    return [k for k, _ in done], [ctrl for _, ctrl in done]


def same_knots(a: Knots, b: Knots) -> bool:
    """The same knots: parameters, corners and openness."""
    return a is b or (a.open == b.open and np.array_equal(a.u, b.u) and np.array_equal(a.cusp, b.cusp))


def fitted_curves(desc: np.ndarray, knots: list[Knots]) -> list[np.ndarray]:
    """Bézier control points (F, S, 4) of each contour of frames (F, C, N) between its knots."""
    return [fit(desc[:, c], knots[c])[0] for c in range(desc.shape[1])]


def output_frames(job: Job, config) -> list[list[OutPart]]:
    """Every output frame's parts of a whole job, as the write stage's options say (``config``, a
    ``WriteConfig``: Béziers or polygons, their tolerance and corners), with the knots the write
    stage would choose."""
    if config.curves != "bezier":
        return [output_parts(job.target_layout, i, polygons=job.result) for i in range(job.result.shape[0])]
    knots = first_knots(job, config.corner)
    for start in range(0, job.result_desc.shape[0], BATCH):
        knots, _ = plan_knots(job.result_desc[start:start + BATCH], config.tolerance, knots)
    curves = fitted_curves(job.result_desc, knots)
    return [output_parts(job.target_layout, i, curves=curves, knots=knots) for i in range(job.result_desc.shape[0])]


def output_digest_of(job: Job, registry: StageRegistry | None = None) -> str:
    """The job digest written into every output's metadata: the capture's, the target keys and the
    options of every stage from the retarget on (``registry``: see :func:`planning_registry`)."""
    extra = [f"fps={job.spec.output.fps!r}"]
    registry = planning_registry(job.spec, registry)
    return output_digest(job.capture_digest or capture_digest_of(job.spec, registry), job.spec.target.keys,
                         settings(output_steps(job.spec, registry)) + extra)
