"""SVG bytes to an XML tree, safely: plain or gzip-compressed (``.svgz``), through defusedxml.

defusedxml refuses entity declarations and external entities (billion laughs, XXE); gzip input is
decompressed with a cap (:data:`MAX_BYTES`), so a small compressed file cannot expand without bound.
Every failure is an :class:`~svgretarget.errors.InputError` of one line naming the file.
"""

from __future__ import annotations

import zlib

from ..errors import InputError

#: Largest decompressed size of a gzip-compressed SVG, in bytes.
MAX_BYTES = 256 * 1024 * 1024
_GZIP_MAGIC = b"\x1f\x8b"


def local(tag) -> str:
    """An element's tag without its namespace (``""`` for comments and processing instructions)."""
    return tag.rsplit("}", 1)[-1] if isinstance(tag, str) else ""


def read_bytes(path: str, limit: int = -1) -> bytes:
    """The file's bytes (the first ``limit`` of them), with the errors a user can act on."""
    try:
        with open(path, "rb") as fh:
            data = fh.read(limit)
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise InputError(f"{path}: is a folder, expected an SVG file") from None
    except OSError as exc:
        raise InputError(f"{path}: cannot read: {exc.strerror}") from None
    if not data.strip():
        raise InputError(f"{path}: the file is empty")
    return data


def _too_big(path: str) -> InputError:
    return InputError(f"{path}: refused: decompresses to more than {MAX_BYTES // (1024 * 1024)} MiB")


def _bad_gzip(path: str, exc: Exception) -> InputError:
    return InputError(f"{path}: not a readable gzip-compressed SVG: {exc}")


def gunzip(path: str, data: bytes) -> bytes:
    """Decompress gzip ``data`` (one or more members) up to :data:`MAX_BYTES`."""
    out, total = [], 0
    while data:
        d = zlib.decompressobj(wbits=31)
        try:
            while True:
                chunk = d.decompress(data, MAX_BYTES + 1 - total)
                total += len(chunk)
                out.append(chunk)
                if total > MAX_BYTES:
                    raise _too_big(path)
                if d.eof or not d.unconsumed_tail:
                    break
                data = d.unconsumed_tail
        except zlib.error as exc:
            raise _bad_gzip(path, exc) from None
        if not d.eof:
            raise _bad_gzip(path, "the compressed data is cut short")
        data = d.unused_data
        if data[:2] != _GZIP_MAGIC:  # trailing garbage after the last member is ignored, as gzip does
            break
    return b"".join(out)


#: Leading bytes of files given where an SVG belongs, named in the error (images, video, ...).
_MAGIC = ((b"GIF8", "a GIF image"), (b"\x89PNG", "a PNG image"), (b"\xff\xd8\xff", "a JPEG image"),
          (b"%PDF", "a PDF document"), (b"PK\x03\x04", "a zip archive"), (b"\x1a\x45\xdf\xa3", "a WebM or MKV video"))
_BOMS = (b"\xef\xbb\xbf", b"\xff\xfe", b"\xfe\xff")


def check_text(path: str, head: bytes) -> None:
    """Refuse data that is not XML text at all (an image, a video) with one line naming what it
    looks like, before a parser calls it malformed XML."""
    if head.startswith(_BOMS) or head.lstrip()[:1] == b"<":
        return
    what = next((name for magic, name in _MAGIC if head.startswith(magic)), None)
    if what is None and head[4:8] == b"ftyp":
        what = "an MP4 or MOV video"
    if what is None and head[:4] == b"RIFF" and head[8:12] == b"WEBP":
        what = "a WebP image"
    raise InputError(f"{path}: not an SVG file ({what or 'it does not start with an XML tag'})")


def svg_bytes(path: str) -> bytes:
    """The SVG text of a file, decompressed when it is gzip data (whatever its name)."""
    data = read_bytes(path)
    if data[:2] == _GZIP_MAGIC:
        data = gunzip(path, data)
        if not data.strip():
            raise InputError(f"{path}: the file is empty")
    check_text(path, data[:64])
    return data


def xml_error(path: str, exc: Exception) -> InputError:
    """The one-line error for an XML parser's exception."""
    from defusedxml import DefusedXmlException

    if isinstance(exc, DefusedXmlException):
        return InputError(f"{path}: refused unsafe XML ({type(exc).__name__}): entities are not allowed")
    line, col = getattr(exc, "position", (0, 0))
    return InputError(f"{path}:{line}:{col}: malformed XML: {getattr(exc, 'msg', exc)}")


def parse_svg(path: str):
    """The root element of an SVG file; refuses unsafe XML and a root that is not ``<svg>``."""
    import defusedxml.ElementTree as ET
    from defusedxml import DefusedXmlException

    data = svg_bytes(path)
    try:
        root = ET.fromstring(data, forbid_dtd=False, forbid_entities=True, forbid_external=True)
    except (DefusedXmlException, ET.ParseError) as exc:
        raise xml_error(path, exc) from None
    if local(root.tag) != "svg":
        raise InputError(f"{path}: not an SVG file (root element is <{local(root.tag)}>)")
    return root


class _CappedGzip:
    """A read-only stream of a gzip file's decompressed bytes that stops at :data:`MAX_BYTES`."""

    def __init__(self, path: str):
        import gzip

        self.path = path
        self.fh = gzip.open(path, "rb")
        self.total = 0

    def read(self, size: int = -1) -> bytes:
        import gzip

        try:
            chunk = self.fh.read(size if size is not None and size >= 0 else MAX_BYTES + 1)
        except (gzip.BadGzipFile, EOFError, zlib.error, OSError) as exc:
            raise _bad_gzip(self.path, exc) from None
        self.total += len(chunk)
        if self.total > MAX_BYTES:
            raise _too_big(self.path)
        return chunk

    def close(self) -> None:
        self.fh.close()


def iterparse(path: str):
    """``iterparse`` start and end events of a file (plain or gzip), with the errors of
    :func:`parse_svg`."""
    import defusedxml.ElementTree as ET
    from defusedxml import DefusedXmlException

    head = read_bytes(path, 64)
    source = _CappedGzip(path) if head[:2] == _GZIP_MAGIC else path
    if source is path:
        check_text(path, head)
    try:
        it = ET.iterparse(source, events=("start", "end"), forbid_dtd=False, forbid_entities=True,
                          forbid_external=True)
        for item in it:
            yield item
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    except (DefusedXmlException, ET.ParseError) as exc:
        raise xml_error(path, exc) from None
    finally:
        if not isinstance(source, str):
            source.close()
