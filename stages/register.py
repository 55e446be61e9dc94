"""``register``: Fourier descriptors, each character's keys put in one parametrisation."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from svgretarget.config import option
from svgretarget.core.fourier import descriptors
from svgretarget.core.register import register_keys
from svgretarget.errors import InputError
from svgretarget.pipeline import Job


@dataclass(frozen=True)
class RegisterConfig:
    reference: int = option(1, "the key (1-based) the others are aligned to", min=1)
    emphasis: float = option(0.0, "start points are aligned on the coarse shape: frequency w weighs "
                                  "1/|w|**emphasis (0: all alike)", min=0.0)


class Register:
    """Fourier descriptors; each character's keys put in one parametrisation by start-point shifts."""

    name = "register"
    streams = True  # a map over frames: the runner may give it a batch at a time
    Config = RegisterConfig
    requires = ("source_samples", "frame_samples", "target_samples", "target_layout")
    provides = ("source_desc", "frame_desc", "target_desc", "target_shifts")

    def __init__(self, config: RegisterConfig):
        self.config = config

    def __call__(self, job: Job) -> Job:
        k = job.target_samples.shape[0]
        ref = self.config.reference - 1
        if ref >= k:
            raise InputError(f"register.reference: {ref + 1} is past the last key ({k})")
        tgt = descriptors(job.target_samples)
        closed = [c for part in job.target_layout for c in part.closed]
        shifts = np.zeros(tgt.shape[:2])
        for p, is_closed in enumerate(closed):
            if is_closed:  # open paths keep their start: it is a real correspondence
                tgt[:, p], shifts[:, p] = register_keys(tgt[:, p], ref, self.config.emphasis)
        if job.source_samples is None:  # applying a saved motion: the target alone
            return dataclasses.replace(job, target_desc=tgt, target_shifts=shifts)
        src = descriptors(job.source_samples)
        for p in range(src.shape[1]):
            src[:, p], _ = register_keys(src[:, p], ref, self.config.emphasis)
        # the frames' descriptors replace their samples (one copy of a long sequence, not two)
        return dataclasses.replace(job, source_desc=src, frame_desc=descriptors(job.frame_samples), frame_samples=None,
                                   target_desc=tgt, target_shifts=shifts)
