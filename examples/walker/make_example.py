"""Regenerate the walker example: a figure walks in 4 key poses (contact, down, passing, up);
an abstract character with a hole in its body walks the same way. The frames are poses between
the keys (leg and arm angles in between), not blends of the key outlines.
Run from the repository root: ``python examples/walker/make_example.py``.
"""

from __future__ import annotations

import os

import numpy as np

from svgretarget.testing import bezier_path_data, layered_svg, limbs_outline, redraw

HERE = os.path.dirname(os.path.abspath(__file__))
DEG = np.pi / 180
KEYS = ["contact", "down", "passing", "up"]
# limb angles (y down: 90 degrees points down): front leg, back leg, front arm, back arm, head
POSES = {
    "contact": [65, 115, 40, 140, -90],
    "down": [75, 105, 55, 125, -88],
    "passing": [88, 92, 80, 100, -90],
    "up": [100, 80, 120, 60, -92],
}
SOURCE_LEN = [1.1, 1.1, 0.9, 0.9, 0.7]
SOURCE_W = [0.2, 0.2, 0.13, 0.13, 0.3]
TARGET_LEN = [1.1, 1.1, 1.2, 1.2, 0.4]
TARGET_W = [0.3, 0.3, 0.18, 0.18, 0.5]


def figure(angles, lengths, widths, sx=0.8, sy=1.0):
    z = limbs_outline([a * DEG for a in angles], lengths, width=widths)
    return sx * z.real + 1j * sy * z.imag


def place(z, x):
    return complex(x, 150) + 38 * z


def main() -> None:
    rng = np.random.default_rng(11)
    src = [figure(POSES[k], SOURCE_LEN, SOURCE_W) for k in KEYS]
    tgt = [figure(POSES[k], TARGET_LEN, TARGET_W, 1.0, 0.8) for k in KEYS]
    holes = [0.35 * z[::-1] + 0.1j for z in tgt]  # drawn the other way: a hole
    frames = []
    count = 32
    for i in range(count):
        p = (i / count * 4) % 4  # four keys per cycle, then again
        a, b = int(p) % 4, (int(p) + 1) % 4
        f = p - int(p)
        angles = [(1 - f) * x + f * y for x, y in zip(POSES[KEYS[a]], POSES[KEYS[b]])]
        bob = -6 * np.cos(2 * np.pi * p / 2)
        z = place(figure(angles, SOURCE_LEN, SOURCE_W), 70 + 8 * i) + 1j * bob
        frames.append((f"frame {i + 1:02d}", [("figure", bezier_path_data(redraw(z, int(rng.integers(0, len(z))))))]))
    ink = "fill:#e17055;stroke:#6b2d1f;stroke-width:2"
    with open(os.path.join(HERE, "source_keys.svg"), "w") as fh:
        fh.write(layered_svg([(k, [("figure", bezier_path_data(place(z, 200)))]) for k, z in zip(KEYS, src)], styles=[ink]))
    with open(os.path.join(HERE, "source_frames.svg"), "w") as fh:
        fh.write(layered_svg(frames, styles=[ink]))
    with open(os.path.join(HERE, "target_keys.svg"), "w") as fh:
        fh.write(layered_svg([(k, [("body", bezier_path_data(place(z, 200)) + " " + bezier_path_data(place(h, 200), 24))])
                              for k, z, h in zip(KEYS, tgt, holes)],
                             styles=["fill:#0984e3;stroke:#053c66;stroke-width:2;fill-rule:nonzero"]))


if __name__ == "__main__":
    main()
