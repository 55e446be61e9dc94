"""What svgretarget wrote in a folder, so that it never overwrites a file it did not write.

Each output folder gets ``.svgretarget-manifest.json``: the names of the files written there and
the SHA-256 of the bytes written. A file is ours to replace only while it is listed and its bytes
are unchanged (a frame touched up by hand afterwards belongs to the user).
"""

from __future__ import annotations

import hashlib
import json
import os

from ..errors import InputError
from .svgout import atomic_write

NAME = ".svgretarget-manifest.json"


def digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def read(folder: str) -> dict[str, str]:
    """``{file name: sha256}`` of what svgretarget wrote in ``folder`` (empty if nothing)."""
    path = os.path.join(folder, NAME)
    try:
        with open(path, encoding="utf-8") as fh:
            data = json.load(fh)
        files = data.get("files", {})
        return {str(k): str(v) for k, v in files.items()} if isinstance(files, dict) else {}
    except (OSError, ValueError):
        return {}


def foreign(paths: list[str]) -> list[str]:
    """Those of ``paths`` that exist and were not written, as they are now, by svgretarget."""
    out = []
    cache: dict[str, dict[str, str]] = {}
    for p in paths:
        if not os.path.lexists(p):
            continue
        folder, name = os.path.split(os.path.abspath(p))
        known = cache.setdefault(folder, read(folder))
        if os.path.isdir(p) or name not in known:
            out.append(p)
            continue
        with open(p, "rb") as fh:
            if digest(fh.read()) != known[name]:
                out.append(p)
    return out


def check(paths: list[str], force: bool) -> None:
    """Refuse to write over files svgretarget did not write, unless ``force``."""
    if force:
        return
    bad = foreign(paths)
    if bad:
        more = f" and {len(bad) - 3} more" if len(bad) > 3 else ""
        raise InputError(f"will not overwrite files svgretarget did not write (or that were changed "
                         f"since): {', '.join(bad[:3])}{more}; use --force to overwrite them")


def record(folder: str, written: dict[str, bytes | str], stale_prefix: str | None = None) -> list[str]:
    """Add written files (``{name: bytes written, or their digest}``) to the folder's manifest;
    remove our own stale files matching a prefix.

    Returns the stale files removed (frames of an earlier, longer run, unchanged since).
    """
    known = read(folder)
    removed = []
    if stale_prefix is not None:
        for name, sha in sorted(known.items()):
            if name.startswith(stale_prefix) and name not in written:
                path = os.path.join(folder, name)
                try:
                    with open(path, "rb") as fh:
                        same = digest(fh.read()) == sha
                except OSError:
                    same = False
                if same:
                    os.unlink(path)
                    removed.append(path)
                known.pop(name)
    known.update({name: data if isinstance(data, str) else digest(data) for name, data in written.items()})
    text = json.dumps({"tool": "svgretarget", "files": dict(sorted(known.items()))}, indent=1) + "\n"
    atomic_write(os.path.join(folder, NAME), text)
    return removed
