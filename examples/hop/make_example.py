"""Regenerate the `hop` example: a bean-shaped character hops; a ghost with an eye follows.

Run from the repository root: ``python examples/hop/make_example.py``. The frames are exact
blends of the source keys under known similarities, drawn as cubic Béziers from varying start
points and in both directions, so the example doubles as a ground-truth case.
"""

from __future__ import annotations

import os

import numpy as np

from svgretarget.testing import bezier_path_data, blob, layered_svg, make_frame, redraw

HERE = os.path.dirname(os.path.abspath(__file__))

# source keys: rest, squash, stretch (drawn where the character stands at rest)
SRC = [
    blob([(2, 0.08, 0.0), (3, 0.05, 0.4)], center=200 + 200j, size=40, aspect=1.15),
    blob([(2, 0.18, 0.0), (3, 0.04, 1.0)], center=200 + 210j, size=46, aspect=0.7),
    blob([(2, 0.10, 1.2), (3, 0.09, 0.2)], center=200 + 190j, size=36, aspect=1.6),
]
# target keys in the same poses: a ghost-like body and an eye
TGT_BODY = [
    blob([(2, 0.05, 0.3), (4, 0.04, 0.0), (5, 0.03, 1.0)], center=200 + 200j, size=42, aspect=1.25),
    blob([(2, 0.15, 0.3), (4, 0.05, 0.0), (5, 0.03, 1.0)], center=200 + 212j, size=48, aspect=0.75),
    blob([(2, 0.08, 1.5), (4, 0.06, 0.0), (5, 0.04, 1.0)], center=200 + 188j, size=37, aspect=1.7),
]
TGT_EYE = [
    blob([], center=212 + 185j, size=7, aspect=1.3),
    blob([], center=214 + 200j, size=8, aspect=0.8),
    blob([], center=210 + 165j, size=6, aspect=1.6),
]


def motion(count: int = 24):
    """Per frame: (weights, scale, translation, start sample, reversed)."""
    rng = np.random.default_rng(7)
    out = []
    for i in range(count):
        phase = i / count
        # weights of rest / squash / stretch over one hop
        sq = max(0.0, np.cos(2 * np.pi * phase)) ** 2
        st = max(0.0, np.sin(2 * np.pi * phase)) ** 2 * (1 - sq)
        w = np.array([1 - sq - st, sq, st])
        height = -60 * max(0.0, np.sin(np.pi * (2 * phase % 1.0))) if 0.1 < phase < 0.9 else 0.0
        lean = np.radians(12) * np.sin(2 * np.pi * phase)
        pivot = 200 + 200j
        scale = np.exp(1j * lean)
        shift = (-120 + 240 * phase) + 1j * height
        start = int(rng.integers(0, len(SRC[0])))
        out.append((w, scale, pivot - scale * pivot + shift, start, bool(i % 3 == 1)))
    return out


def frames(count: int = 24):
    """The source outline of each frame, drawn from its own start point and direction."""
    return [redraw(make_frame(SRC, w, s, t).outline, start=start, reverse=rev)
            for w, s, t, start, rev in motion(count)]


def truth(count: int = 24):
    """The true target of each frame: [body, eye] under the same blend and similarity."""
    return [[make_frame(TGT_BODY, w, s, t).outline, make_frame(TGT_EYE, w, s, t).outline]
            for w, s, t, _, _ in motion(count)]


def main() -> None:
    keys = ["rest", "squash", "stretch"]
    with open(os.path.join(HERE, "source_keys.svg"), "w") as fh:
        fh.write(layered_svg([(k, [("body", bezier_path_data(z))]) for k, z in zip(keys, SRC)]))
    with open(os.path.join(HERE, "target_keys.svg"), "w") as fh:
        fh.write(layered_svg([(k, [("body", bezier_path_data(b)), ("eye", bezier_path_data(e, 16))])
                              for k, b, e in zip(keys, TGT_BODY, TGT_EYE)],
                             styles=["fill:#f2f2f2;stroke:#333333;stroke-width:2", "fill:#222222"]))
    with open(os.path.join(HERE, "source_frames.svg"), "w") as fh:
        fh.write(layered_svg([(f"frame {i + 1:02d}", [("body", bezier_path_data(z))])
                              for i, z in enumerate(frames())]))


if __name__ == "__main__":
    main()
