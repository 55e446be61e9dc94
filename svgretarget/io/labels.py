"""Pairing drawings by label."""

from __future__ import annotations


def match_labels(reference: list, labels: list) -> list[int]:
    """Indices putting ``labels`` in ``reference``'s order when both hold the same unique labels;
    otherwise document order (the caller has checked the counts)."""
    if len(set(reference)) == len(reference) == len(labels) and set(labels) == set(reference):
        where = {name: i for i, name in enumerate(labels)}
        return [where[name] for name in reference]
    return list(range(len(labels)))
