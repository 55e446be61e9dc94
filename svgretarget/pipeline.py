"""The stage protocol, stage discovery and the runner.

A stage is a class with

* ``name`` (str) and ``Config`` (a frozen dataclass of its options, all with defaults);
* ``requires`` and ``provides``: names of :class:`Job` fields it reads and fills;
* ``__init__(self, config)`` and ``__call__(self, job) -> Job``, returning a new job
  (``dataclasses.replace``), never ``None``.

Stages are found through the entry-point group ``svgretarget.stages`` (the built-in ones too) or
named ``package.module:Class`` in a job. Each is checked when it is loaded, not when it first runs.

Two optional parts let a long sequence stream: ``streams = True`` says a stage is a map over
frames (the runner may give it one batch of frames at a time), and ``begin``, ``add`` and
``finish`` let a writing stage take the batches as they are done (see :func:`run_from`).

The parts live in their own modules: :mod:`.job` (the value passed between stages),
:mod:`.registry` (discovery and checks), :mod:`.batches` (cutting a job into batches),
:mod:`.parallel` (running batches here or in worker processes) and :mod:`.runner` (running a
pipeline). This module gathers what a stage or a caller needs, under the names they import.
"""

from __future__ import annotations

from .batches import (KEPT_FOR_SINK, ROW_FIELDS, core_rows, drop_context, frame_batches, join_rows,
                      row_batches, rows_in, take_rows)
from .job import Job, PartLayout
from .parallel import call_stage, worker_count
from .registry import (GROUP, StageRegistry, check_order, output_steps, settings, split_capture,
                       validate_stage)
from .runner import BATCH, is_sink, run, run_from, streams

__all__ = ["BATCH", "GROUP", "KEPT_FOR_SINK", "ROW_FIELDS", "Job", "PartLayout", "StageRegistry", "call_stage",
           "check_order", "core_rows", "drop_context", "frame_batches", "is_sink", "join_rows", "output_steps",
           "row_batches", "rows_in", "run", "run_from", "settings", "split_capture", "streams", "take_rows",
           "validate_stage", "worker_count"]
