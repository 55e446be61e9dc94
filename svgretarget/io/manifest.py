"""What svgretarget wrote in a folder, so that it never overwrites a file it did not write.

Each output folder gets ``.svgretarget-manifest.json``: the names of the files written there, the
SHA-256 of the bytes written and the digest of the job that wrote them. A file is ours to replace
while it is listed and its bytes are unchanged, or while it carries a seal that matches (the SVG
and HTML files svgretarget writes end with one, :func:`svgretarget.io.provenance.sealed`). A
frame touched up by hand afterwards belongs to the user.

Every command that writes goes through :func:`check` before its work and :func:`record` after
(:func:`write_file` does both for a file written in one piece).
"""

from __future__ import annotations

import hashlib
import json
import os

from ..errors import InputError
from .provenance import sealed
from .svgout import atomic_write

NAME = ".svgretarget-manifest.json"


def digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _load(folder: str) -> dict:
    try:
        with open(os.path.join(folder, NAME), encoding="utf-8") as fh:
            data = json.load(fh)
        return data if isinstance(data, dict) else {}
    except (OSError, ValueError):
        return {}


def _names(data: dict, key: str) -> dict[str, str]:
    found = data.get(key, {})
    return {str(k): str(v) for k, v in found.items()} if isinstance(found, dict) else {}


def read(folder: str) -> dict[str, str]:
    """``{file name: sha256}`` of what svgretarget wrote in ``folder`` (empty if nothing)."""
    return _names(_load(folder), "files")


def jobs(folder: str) -> dict[str, str]:
    """``{file name: job digest}`` of the files a job wrote in ``folder`` (as recorded)."""
    return _names(_load(folder), "jobs")


def foreign(paths: list[str]) -> list[str]:
    """Those of ``paths`` that exist and were not written, as they are now, by svgretarget."""
    out = []
    cache: dict[str, dict[str, str]] = {}
    for p in paths:
        if not os.path.lexists(p):
            continue
        folder, name = os.path.split(os.path.abspath(p))
        if folder not in cache:  # (not setdefault: it would read the manifest for every path)
            cache[folder] = read(folder)
        known = cache[folder]
        if os.path.isdir(p):
            out.append(p)
            continue
        if name in known:
            with open(p, "rb") as fh:
                if digest(fh.read()) == known[name]:
                    continue
        if not sealed(p):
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


def record(folder: str, written: dict[str, bytes | str], stale_prefix: str | None = None,
           job: str | None = None) -> list[str]:
    """Add written files (``{name: bytes written, or their digest}``) to the folder's manifest,
    with the digest of the ``job`` that wrote them; remove our own stale files matching a prefix.

    Returns the stale files removed (frames of an earlier, longer run, unchanged since).
    """
    data = _load(folder)
    known, made = _names(data, "files"), _names(data, "jobs")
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
                made.pop(name, None)
    known.update({name: data if isinstance(data, str) else digest(data) for name, data in written.items()})
    for name in written:
        if job:
            made[name] = job
        else:
            made.pop(name, None)
    body = {"tool": "svgretarget", "files": dict(sorted(known.items()))}
    if made:
        body["jobs"] = dict(sorted(made.items()))
    atomic_write(os.path.join(folder, NAME), json.dumps(body, indent=1) + "\n")
    return removed


def write_file(path: str, data, force: bool = False, seal: bool = False, job: str | None = None) -> str:
    """Write one file under the rule: refused if it would replace a file svgretarget did not write
    (unless ``force``), written atomically (with ``seal``, sealed: an SVG or HTML file), then
    recorded in its folder's manifest. Returns the SHA-256 of the bytes written.

    A command checks its outputs with :func:`check` before its work too; this checks again, for
    a file made in the meantime.
    """
    check([path], force)
    sha = atomic_write(path, data, seal=seal)
    record(os.path.dirname(os.path.abspath(path)), {os.path.basename(path): sha}, job=job)
    return sha
