"""A Python entry point over the pipeline for outlines already in memory (no SVG files)."""

from __future__ import annotations

import numpy as np

from .config import JobSpec, OutputSpec, SourceSpec, StageSpec, TargetSpec, build
from .errors import ConfigError
from .io.svgread import Document, Drawing, Page, Part
from .pipeline import Job, StageRegistry, run_from

CAPTURE_STAGES = ("sample", "register", "fourier", "multiscale", "retarget")


def _drawing(label: str, parts) -> Drawing:
    if isinstance(parts, np.ndarray):
        parts = [parts]
    return Drawing(label, tuple(Part(f"part-{j + 1}", (np.asarray(z, dtype=complex),), (True,))
                                for j, z in enumerate(parts)))


def capture_retarget(source_keys, frames, target_keys, stages=CAPTURE_STAGES, options=None,
                     registry: StageRegistry | None = None) -> Job:
    """Run the capture and retarget stages on closed outlines given as complex arrays.

    Parameters
    ----------
    source_keys : list of K complex ndarrays, each (M_k,)
        The source character's outline in each key pose.
    frames : list of F complex ndarrays
        The source outline in each frame.
    target_keys : list of K complex ndarrays, or of K lists of P arrays
        The target character (one or several closed outlines) in each key pose.
    stages : sequence of str
        Stage names, without ``load`` and ``write``.
    options : dict, optional
        ``{stage name: {option: value}}``.

    Returns
    -------
    Job
        ``job.result`` holds the retargeted contours, complex (F, P, M); ``job.fit`` the motion.
    """
    registry = registry or StageRegistry.installed()
    options = options or {}
    errors: list[str] = []
    steps = []
    for i, name in enumerate(stages):
        cfg = build(registry.get(name).Config, options.get(name, {}), f"pipeline[{i}].with", errors)
        steps.append(StageSpec(name, cfg))
    if errors:
        raise ConfigError(errors)
    spec = JobSpec(SourceSpec("<memory>", "<memory>"), TargetSpec("<memory>"), OutputSpec(), tuple(steps))
    src = Document("<source keys>", Page(), tuple(_drawing(f"key {i + 1}", z) for i, z in enumerate(source_keys)))
    tgt = Document("<target keys>", Page(), tuple(_drawing(f"key {i + 1}", z) for i, z in enumerate(target_keys)))
    fr = tuple(_drawing(f"frame {i + 1}", z) for i, z in enumerate(frames))
    job = Job(spec=spec, source_keys=src, target_keys=tgt, frames=fr, page=Page())
    return run_from(job, registry)
