"""The kinds of output a job can write, in one table.

Each row says which ``output.*`` key names it, whether that names a folder (a file per frame) or
a file, whether its files are sealed text (see :func:`svgretarget.io.provenance.sealed`), and how
its files follow from the key's value and the frame numbers. Everything that asks "what will this
job write?" reads :data:`KINDS`: the overwrite check of ``run`` (and every command that runs a
job) before any work, ``validate``, the write stage, and ``batch`` (its clash check between jobs,
the probes of the output folders, ``--resume``). A new kind of output is a new row here (and its
writer in the write stage).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Callable, Sequence


def _per_frame(suffix: str) -> Callable[[str, Sequence[int]], list[str]]:
    def files(folder: str, numbers: Sequence[int]) -> list[str]:
        return [os.path.join(folder, f"frame-{n:04d}{suffix}") for n in numbers]
    return files


def _one(path: str, numbers: Sequence[int]) -> list[str]:
    return [path]


@dataclass(frozen=True)
class OutputKind:
    """One kind of output: ``output.<key>`` names where it goes."""

    name: str
    key: str
    folder: bool  # the key names a folder of per-frame files (else one file)
    sealed: bool  # its files end with svgretarget's seal (SVG text)
    files: Callable[[str, Sequence[int]], list[str]]  # (the key's value, frame numbers) -> its files

    def place(self, output) -> str | None:
        """Where this kind goes for an ``OutputSpec`` (None: not asked for)."""
        return getattr(output, self.key, None)

    def planned_paths(self, output, numbers: Sequence[int]) -> list[str]:
        """The files this kind writes for frames ``numbers`` (none when not asked for)."""
        place = self.place(output)
        return self.files(place, numbers) if place else []


KINDS: tuple[OutputKind, ...] = (
    OutputKind("frames", "frames", True, True, _per_frame(".svg")),
    OutputKind("animation", "animation", False, True, _one),
    OutputKind("layered", "layered", False, True, _one),
    OutputKind("lottie", "lottie", False, False, _one),
    OutputKind("motion", "motion", False, False, _one),
    OutputKind("video", "video", False, False, _one),
    OutputKind("png", "png", True, False, _per_frame(".png")),
)


def kinds() -> tuple[OutputKind, ...]:
    """The table as it is now (read at each call, so that a kind added to :data:`KINDS` counts)."""
    return KINDS


def places(output) -> list[tuple[OutputKind, str]]:
    """``(kind, folder or file)`` of each output a job asks for, in table order."""
    return [(k, k.place(output)) for k in kinds() if k.place(output)]


def frame_numbers(pjob) -> Sequence[int]:
    """The numbers of the frames a job will write: those of a saved motion, else every source
    frame (frames skipped as bad are written by no kind: a superset is safe to check)."""
    if pjob.frame_numbers:
        return tuple(pjob.frame_numbers)
    from .io.frames import open_frames

    # tolerant: a bad frame is the run's to report (or skip), not the count's
    return range(1, len(open_frames(pjob.spec.source.frames, tolerant=True)) + 1)


def planned_paths(pjob, numbers: Sequence[int] | None = None) -> list[str]:
    """Every file a job will write, before it runs (``numbers``: its frame numbers, when known).
    The frames are counted only when a per-frame kind is asked for."""
    out = pjob.spec.output
    asked = places(out)
    if numbers is None:
        numbers = frame_numbers(pjob) if any(k.folder for k, _ in asked) else ()
    return [p for k, _ in asked for p in k.planned_paths(out, numbers)]


def existing_planned(pjob) -> list[str]:
    """Those of :func:`planned_paths` that exist now: what a run would write over. The frames
    are counted only when a per-frame kind's folder exists (else none of its files can)."""
    out = pjob.spec.output
    asked = places(out)
    numbers = None if any(k.folder and os.path.isdir(p) for k, p in asked) else ()
    return [p for p in planned_paths(pjob, numbers) if os.path.lexists(p)]


def place_problems(output) -> list[str]:
    """``output.KEY: ...`` for each place that cannot take its kind: a folder kind on an existing
    file, a file kind on a folder, two kinds on one place."""
    problems = []
    seen: dict[str, OutputKind] = {}
    for kind, place in places(output):
        if kind.folder and os.path.exists(place) and not os.path.isdir(place):
            problems.append(f"output.{kind.key}: {place} exists and is not a folder")
        elif not kind.folder and os.path.isdir(place):
            problems.append(f"output.{kind.key}: {place} is a folder, expected a file name")
        other = seen.setdefault(os.path.abspath(place), kind)
        # folders may be shared (frame-0001.svg and frame-0001.png do not clash); files not
        if other.key != kind.key and not (other.folder and kind.folder):
            problems.append(f"output.{kind.key}: {place} is output.{other.key} too")
    return problems
