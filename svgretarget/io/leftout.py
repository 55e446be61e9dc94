"""What a reading left out, by design, and the line that says so.

Text, images, clip paths, masks, markers and filters are not read as parts (the outlines are
drawn without them), and a ``<use>`` of a missing element and a shape with neither fill nor
stroke are skipped. The reader records each as
``(kind, name)``: ``name`` is ``#id`` of the element left out (for clip paths, masks, markers and
filters, of the one referred to), or ``""`` when it has none.
"""

from __future__ import annotations

from collections import Counter

#: The kinds, each with its singular and plural.
NOUNS = {
    "text": ("text", "texts"),
    "image": ("image", "images"),
    "clip-path": ("clip-path", "clip-paths"),
    "mask": ("mask", "masks"),
    "marker": ("marker", "markers"),
    "filter": ("filter", "filters"),
    "use": ("<use> of a missing element", "<use>s of missing elements"),
    "invisible": ("shape with no fill or stroke", "shapes with no fill or stroke"),
}

#: Names shown per kind before "...".
SHOWN = 5


def merge(*groups) -> tuple:
    """One record for several drawings: each named item once, unnamed ones as many times as in
    the drawing that has most of them; in order of first appearance."""
    most: Counter = Counter()
    order: dict = {}
    for items in groups:
        for item in items:
            order.setdefault(item, len(order))
        for item, n in Counter(items).items():
            most[item] = max(most[item], n)
    return tuple(item for item in sorted(order, key=order.get) for _ in range(most[item]))


def describe(items) -> str:
    """``"2 clip-paths (#clip1, #clip7), 1 text (#title)"``, or ``""`` when nothing was left out.

    Examples
    --------
    >>> describe([("clip-path", "#clip1"), ("text", "#title"), ("clip-path", "#clip7")])
    '2 clip-paths (#clip1, #clip7), 1 text (#title)'
    >>> describe([("image", ""), ("image", "")])
    '2 images'
    """
    by_kind: dict = {}
    for kind, name in items:
        by_kind.setdefault(kind, []).append(name)
    out = []
    for kind in by_kind:  # in order of first appearance
        names = by_kind[kind]
        one, many = NOUNS.get(kind, (kind, kind + "s"))
        shown = [n for n in dict.fromkeys(names) if n]
        more = ", ..." if len(shown) > SHOWN else ""
        tail = f" ({', '.join(shown[:SHOWN])}{more})" if shown else ""
        out.append(f"{len(names)} {one if len(names) == 1 else many}{tail}")
    return ", ".join(out)


def line(items) -> str:
    """``"left out: ..."`` or ``""``."""
    text = describe(items)
    return f"left out: {text}" if text else ""


def job_lines(job) -> list[str]:
    """``"FILE: left out: ..."`` for each input of a job that left something out: the source
    keys, the source frames (one line for a folder or glob), the target keys."""
    out, seen = [], set()
    for source in (job.source_keys, job.frames, job.target_keys):
        name = getattr(source, "path", None) or getattr(source, "spec", None)
        items = getattr(source, "left_out", ())
        if name and items and name not in seen:
            seen.add(name)
            out.append(f"{name}: {line(items)}")
    return out
