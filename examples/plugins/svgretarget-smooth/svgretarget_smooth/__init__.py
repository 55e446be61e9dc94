"""``smooth``: a Gaussian over time on the captured key weights, a plugin stage for svgretarget.

Put it after the weights stage::

    pipeline: [load, sample, register, fourier, multiscale, {use: smooth, with: {sigma: 1.5}}, retarget, write]
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import gaussian_filter1d

from svgretarget.config import option
from svgretarget.pipeline import Job


@dataclass(frozen=True)
class SmoothConfig:
    sigma: float = option(1.0, "Gaussian width in frames (0 leaves the weights as they are)", min=0.0)
    similarity: bool = option(False, "smooth the rotation, scale and translation too")


def smooth_weights(weights: np.ndarray, sigma: float) -> np.ndarray:
    """Smooth weights (F, B, K) along frames; each frame's weights still sum to 1."""
    if sigma <= 0:
        return weights
    w = gaussian_filter1d(weights, sigma, axis=0, mode="nearest")
    return w / w.sum(axis=-1, keepdims=True)


class Smooth:
    """Smooth the captured key weights over time (steadier motion, at the cost of snap)."""

    name = "smooth"
    Config = SmoothConfig
    requires = ("fit",)
    provides = ("fit",)

    def __init__(self, config: SmoothConfig):
        self.config = config

    def __call__(self, job: Job) -> Job:
        fit = job.fit
        new = dataclasses.replace(fit, weights=smooth_weights(fit.weights, self.config.sigma))
        if self.config.similarity and self.config.sigma > 0:
            sig = self.config.sigma
            new = dataclasses.replace(
                new,
                scale=gaussian_filter1d(fit.scale.real, sig, axis=0, mode="nearest")
                + 1j * gaussian_filter1d(fit.scale.imag, sig, axis=0, mode="nearest"),
                translation=gaussian_filter1d(fit.translation.real, sig, axis=0, mode="nearest")
                + 1j * gaussian_filter1d(fit.translation.imag, sig, axis=0, mode="nearest"))
        return dataclasses.replace(job, fit=new)
