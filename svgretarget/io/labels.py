"""Pairing drawings by label."""

from __future__ import annotations

import re


def match_labels(reference: list, labels: list) -> list[int]:
    """Indices putting ``labels`` in ``reference``'s order when both hold the same unique labels;
    otherwise document order (the caller has checked the counts)."""
    if len(set(reference)) == len(reference) == len(labels) and set(labels) == set(reference):
        where = {name: i for i, name in enumerate(labels)}
        return [where[name] for name in reference]
    return list(range(len(labels)))


def _words(label: str) -> set:
    return set(re.findall(r"[^\W_]+", label.lower()))


def unrelated_pairs(reference: list, labels: list) -> bool:
    """Whether pairing ``labels`` with ``reference`` by order (as :func:`match_labels` left them)
    puts together labels that share no word: ``sit`` with ``rest``, not ``frame 8`` with
    ``key 1: frame 8`` (what ``svgretarget keys`` writes for a clip's frame 8).

    Examples
    --------
    >>> unrelated_pairs(["sit", "crouch", "leap"], ["rest", "squash", "stretch"])
    True
    >>> unrelated_pairs(["frame 8", "frame 12"], ["key 1: frame 8", "key 2: frame 12"])
    False
    >>> unrelated_pairs(["a", "b"], ["a", "b"])
    False
    """
    return any(not (_words(a) & _words(b)) for a, b in zip(reference, labels) if a != b)


def _named(labels: list) -> str:
    return ", ".join(repr(x) for x in labels)


def paired_by_order_line(source: list, source_file: str, target: list, target_file: str) -> str:
    """The warning for key poses paired by order whose labels do not match (``""`` when they
    do): one line naming both label lists."""
    if not unrelated_pairs(source, target):
        return ""
    return (f"warning: key poses paired by order, their labels unalike: {source_file} [{_named(source)}] "
            f"with {target_file} [{_named(target)}]; label the target's layers like the source's to pair "
            "them by name")


def count_mismatch(source: list, where: str, target: list, target_file: str, listed: bool = False,
                   motion: bool = False) -> str:
    """The error for key poses that do not pair up (``source`` from ``where``, ``target`` from
    ``target_file``), saying what to do: the poses to draw, or to remove, by name.

    ``listed``: the source keys are frames listed in the job (``source.keys.frames``), which can
    list other ones; ``motion``: the source keys are a saved motion's, fixed.
    """
    k, m = len(source), len(target)
    head = f"key count mismatch: {where} has {k} key poses, {target_file} has {m}"
    alike = len(set(source)) == k and len(set(target)) == m
    if m < k:
        # by label when the target's poses are some of the source's, else the last ones
        by_label = alike and set(target) <= set(source)
        missing = [(i, s) for i, s in enumerate(source, 1) if (s not in target if by_label else i > m)]
        poses = ", ".join(f"{s!r} (source key {i})" for i, s in missing)
        many = len(missing) > 1
        fix = f"draw the target in the missing pose{'s' if many else ''} {poses}, as {'layers' if many else 'a layer'} " \
              f"of {target_file}"
        if listed:
            fix += f", or list {m} frames in source.keys.frames"
    else:
        by_label = alike and set(source) <= set(target)
        extra = [(i, t) for i, t in enumerate(target, 1) if (t not in source if by_label else i > k)]
        poses = ", ".join(f"{t!r} (layer {i})" for i, t in extra)
        fix = f"remove the extra pose{'s' if len(extra) > 1 else ''} {poses} from {target_file}"
        if listed:
            fix += f", or list {m} frames in source.keys.frames"
        elif not motion:
            fix += f", or add {'those poses' if len(extra) > 1 else 'that pose'} to {where}"
    return f"{head}: {fix}"
