"""The library's entry points: the pipeline on outlines in memory, and capture and apply as
functions (the ``capture`` and ``apply`` commands call these)."""

from __future__ import annotations

import dataclasses
import os

import numpy as np

from .config import JobSpec, OutputSpec, SourceSpec, StageSpec, TargetSpec, build
from .errors import ConfigError, InputError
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
        cls = registry.get(name)
        cfg = build(cls.Config, options.get(name, {}), f"pipeline[{i}].with", errors)
        steps.append(StageSpec(name, cfg, cls))
    if errors:
        raise ConfigError(errors)
    spec = JobSpec(SourceSpec("<memory>", "<memory>"), TargetSpec("<memory>"), OutputSpec(), tuple(steps))
    src = Document("<source keys>", Page(), tuple(_drawing(f"key {i + 1}", z) for i, z in enumerate(source_keys)))
    tgt = Document("<target keys>", Page(), tuple(_drawing(f"key {i + 1}", z) for i, z in enumerate(target_keys)))
    fr = tuple(_drawing(f"frame {i + 1}", z) for i, z in enumerate(frames))
    job = Job(spec=spec, source_keys=src, target_keys=tgt, frames=fr, page=Page())
    return run_from(job, registry)


def capture(spec: JobSpec, out: str, progress=None, registry: StageRegistry | None = None):
    """Run a job's capture stages (up to the weights) and save the motion to ``out``.

    ``registry`` resolves the stages (default: the installed ones, or those ``spec`` was validated
    against).

    Returns
    -------
    Job
        The job after the capture; the motion was written atomically and recorded in the
        folder's manifest (an existing file svgretarget did not write is refused unless
        ``spec.force``).
    """
    from .config import check_job
    from .io import manifest, motion
    from .outputs import motion_of, planning_registry
    from .pipeline import split_capture

    path = os.path.abspath(out)
    if os.path.isdir(path):
        raise InputError(f"-o: {out} is a folder, expected a file name")
    registry = planning_registry(spec, registry)
    before, _ = split_capture(spec, registry)
    check_job(spec, spec.force, outputs=[path])
    job = run_from(Job(spec=dataclasses.replace(spec, pipeline=before), progress=progress), registry,
                   keep=("fit", "frame_numbers", "frame_labels"))
    manifest.write_file(path, motion.to_json(motion_of(job, registry)), spec.force)
    return job


def apply(motion_file: str, target_keys: str, output: OutputSpec, write_options: dict | None = None,
          force: bool = False, progress=None, base_dir: str = ".") -> Job:
    """Retarget a saved motion onto target keys and write the outputs ``output`` asks for.

    The target goes through the same load, sample, register, retarget and write stages as in a
    run (sampled like the capture), so the bytes are the same as the run's.
    """
    from .config import check_job

    job = apply_job(motion_file, target_keys, output, write_options, force, progress, base_dir)
    check_job(job, force)
    return run_from(job)


def apply_job(motion_file: str, target_keys: str, output: OutputSpec, write_options: dict | None = None,
              force: bool = False, progress=None, base_dir: str = ".") -> Job:
    """The job :func:`apply` runs, not yet run: its spec, and the motion loaded into it (the
    batch command uses it to check a job's outputs before running it)."""
    from .config import parse_job
    from .io import motion

    mo = motion.load(motion_file)
    data = {"source": {"keys": "-", "frames": "-"}, "target": {"keys": target_keys},
            "output": {k: getattr(output, k) for k in ("frames", "animation", "layered", "lottie", "fps", "video",
                                                           "png", "side_by_side")},
            "pipeline": ["load", {"use": "sample", "with": {"samples": mo.samples}}, "register", "retarget",
                         {"use": "write", "with": dict(write_options or {})}]}
    spec = parse_job(data, os.path.abspath(base_dir), "command line", check=False)
    spec = dataclasses.replace(spec, source=None, force=force)
    job = Job(spec=spec, fit=mo.fit, page=mo.page, frame_numbers=mo.frame_numbers, frame_labels=mo.frame_labels,
              capture_digest=mo.digest, key_labels=mo.keys, motion_file=motion_file, progress=progress)
    return job
