"""Digests that trace an output back to its job and inputs (written into ``<metadata>``).

Paths do not count, contents do: the same job on the same files gives the same digest (and so
the same bytes) wherever it runs.
"""

from __future__ import annotations

import hashlib
import os


def _files(spec: str) -> list[str]:
    from .svgread import frame_files

    return frame_files(spec) or [spec]


def _feed(h, path: str) -> None:
    # the size, then the bytes in blocks: a long frames file is never in memory whole
    h.update(os.path.getsize(path).to_bytes(8, "little"))
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)


def capture_digest(source_keys: str, frames: str, settings: list[str]) -> str:
    """SHA-256 of the source keys (a file, or which frames are the keys), every frame file and
    the capture settings."""
    h = hashlib.sha256(b"svgretarget capture 1\n")
    if not isinstance(source_keys, str):  # keys taken from the frames (source.keys: {frames: [...]})
        h.update(f"keys={source_keys!r}\n".encode())
        source_keys = ""
    for p in ([source_keys] if source_keys else []) + _files(frames):
        if os.path.isfile(p):
            _feed(h, p)
    for s in settings:
        h.update(s.encode() + b"\n")
    return "sha256:" + h.hexdigest()


def output_digest(capture: str, target_keys: str, settings: list[str]) -> str:
    """SHA-256 of a capture digest, the target keys and the retarget and output settings."""
    h = hashlib.sha256(b"svgretarget output 1\n" + capture.encode() + b"\n")
    if os.path.isfile(target_keys):
        _feed(h, target_keys)
    for s in settings:
        h.update(s.encode() + b"\n")
    return "sha256:" + h.hexdigest()
