"""The value passed from stage to stage: :class:`Job`, and how a target part is written back."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable


@dataclass(frozen=True)
class PartLayout:
    """How one target part is written back: its label and style, and per subpath whether it is
    closed and whether it ran the negative way (a hole, for the nonzero fill rule)."""

    label: str
    style: tuple
    closed: tuple
    reversed: tuple


@dataclass(frozen=True)
class Job:
    """Everything a run knows, passed from stage to stage. Arrays are numpy; see each stage."""

    spec: Any
    source_keys: Any = None  # svgretarget.io.svgread.Document
    target_keys: Any = None  # Document
    frames: Any = ()  # the frames' Drawings, a sequence (svgretarget.io.svgread.FrameSource reads lazily)
    frame_numbers: tuple = ()  # 1-based source number of each frame kept (others were skipped)
    frame_labels: tuple = ()  # label of each frame kept
    capture_digest: str = ""  # of the capture's inputs and settings (set when a motion is applied)
    key_labels: tuple = ()  # the source key labels of an applied motion
    motion_file: str = ""  # the motion file applied, for messages
    skipped: tuple = ()  # (frame label, reason) of frames skipped
    frame_offset: int = 0  # index of frames[0] in the whole sequence (set by the runner for a batch)
    context: tuple = (0, 0)  # frames of a batch before and after its own, for stages that look at neighbours
    page: Any = None  # Page of the source frames
    source_samples: Any = None  # complex (K, P, N): the closed source outlines in each key
    frame_samples: Any = None  # complex (F, P, N); the register stage replaces them by frame_desc
    target_samples: Any = None  # complex (K, P, N): every target contour in each key
    target_layout: tuple = ()  # PartLayout per target part
    target_nodes: Any = None  # per key, per target contour: (u, turn) of the drawn nodes, or None (see sample)
    target_shifts: Any = None  # (K, P) samples each target key was shifted by to register it
    source_desc: Any = None  # registered source key descriptors (K, P, N)
    frame_desc: Any = None  # frame descriptors (F, P, N)
    target_desc: Any = None  # registered target key descriptors (K, P, N)
    similarity: Any = None  # svgretarget.core.similarity.SimilarityFit
    fit: Any = None  # svgretarget.core.weights.Fit
    result: Any = None  # complex (F, P, M): retargeted target contours
    result_desc: Any = None  # complex (F, P, N): their descriptors
    prepared: Any = None  # a batch's value of the writing stage's prepare() (see svgretarget.parallel.prepares)
    written: tuple = ()  # paths written
    log: tuple = ()  # (stage, seconds) per stage run
    progress: Callable | None = field(default=None, compare=False, repr=False)

    def tick(self, stage: str, done: int, total: int) -> None:
        """Report progress (for a progress bar), if anyone listens."""
        if self.progress is not None:
            self.progress(stage, done, total)
