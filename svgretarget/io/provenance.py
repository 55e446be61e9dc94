"""Where an output came from: digests that trace it back to its job and inputs (written into
``<metadata>``), and the seal that ends every SVG file svgretarget writes (so it knows its own).

Paths do not count, contents do: the same job on the same files gives the same digest (and so
the same bytes) wherever it runs.
"""

from __future__ import annotations

import hashlib
import os
import re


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


# --- the seal: how svgretarget knows a text file as its own without the folder's manifest ----

#: What ends every SVG (and HTML) file svgretarget writes: the SHA-256 of every byte before it, in
#: a comment (after the root element, where XML allows one and Inkscape keeps it). A file whose
#: last line is a seal that matches is byte for byte what svgretarget wrote, even where no
#: manifest says so (a file shipped in the repository, a folder copied without its dotfiles);
#: one changed by hand no longer matches, and is the user's.
SEAL_HEAD = b"<!-- svgretarget sha256:"
SEAL_TAIL = b" -->\n"
SEAL_SIZE = len(SEAL_HEAD) + 64 + len(SEAL_TAIL)


def seal_line(hexdigest: str) -> bytes:
    """The seal of a file whose bytes before it hash to ``hexdigest``."""
    return SEAL_HEAD + hexdigest.encode("ascii") + SEAL_TAIL


def sealed(path: str) -> bool:
    """Whether the file at ``path`` ends with a seal that matches the bytes before it."""
    try:
        size = os.path.getsize(path)
        if size < SEAL_SIZE:
            return False
        with open(path, "rb") as fh:
            fh.seek(size - SEAL_SIZE)
            tail = fh.read()
            if not (tail.startswith(SEAL_HEAD) and tail.endswith(SEAL_TAIL)):
                return False
            fh.seek(0)
            h = hashlib.sha256()
            left = size - SEAL_SIZE
            while left:
                block = fh.read(min(left, 1 << 20))
                if not block:
                    return False
                h.update(block)
                left -= len(block)
    except OSError:
        return False
    return tail == seal_line(h.hexdigest())


# --- the provenance in <metadata> ------------------------------------------------------------

RDF_NS = "http://www.w3.org/1999/02/22-rdf-syntax-ns#"
DC_NS = "http://purl.org/dc/elements/1.1/"


def metadata(version: str, digest: str | None = None) -> str:
    """A ``<metadata>`` element (SVG 1.1 section 21) naming the tool and version (``dc:creator``)
    and the job digest (``dc:source``: what the file was made from), as RDF with Dublin Core,
    which Inkscape reads without a warning (an element of an unknown namespace makes it print
    ``WARNING: unknown type``)."""
    source = f' dc:source="{digest}"' if digest else ""
    return (f'<metadata><rdf:RDF xmlns:rdf="{RDF_NS}" xmlns:dc="{DC_NS}"><rdf:Description rdf:about="" '
            f'dc:creator="svgretarget {version}"{source} /></rdf:RDF></metadata>')


_META = re.compile(r'<rdf:Description rdf:about="" dc:creator="svgretarget ([^"\s]+)"(?: dc:source="([^"]+)")? />')


def read_metadata(text: str) -> dict | None:
    """``{"version": ..., "job": ... or None}`` of the provenance :func:`metadata` wrote into
    ``text``; None when there is none."""
    m = _META.search(text)
    return {"version": m.group(1), "job": m.group(2)} if m else None
