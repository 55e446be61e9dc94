"""Regenerate the jumper example: an articulated figure with arms and legs jumps (crouch,
take-off, air, landing); a new character with a separate head jumps the same way, with no split
of the figure into sub-parts. Frames are poses between the keys.
Run from the repository root: ``python examples/jumper/make_example.py``.
"""

from __future__ import annotations

import os

import numpy as np

from svgretarget.testing import bezier_path_data, blob, layered_svg, limbs_outline, redraw

HERE = os.path.dirname(os.path.abspath(__file__))
DEG = np.pi / 180
KEYS = ["crouch", "takeoff", "air", "land"]
# angles (y down): left leg, right leg, left arm, right arm, neck; and leg/arm lengths
POSES = {
    "crouch": ([130, 50, 160, 20, -90], [0.9, 0.9, 0.8, 0.8, 0.6]),
    "takeoff": ([100, 80, -120, -60, -90], [1.6, 1.6, 1.0, 1.0, 0.6]),
    "air": ([150, 30, -150, -30, -90], [1.2, 1.2, 1.1, 1.1, 0.6]),
    "land": ([115, 65, 200, -20, -90], [1.3, 1.3, 0.9, 0.9, 0.6]),
}
WIDTH = [0.17, 0.17, 0.12, 0.12, 0.25]


def figure(angles, lengths, widths=WIDTH, sx=0.8, sy=1.0):
    z = limbs_outline([a * DEG for a in angles], lengths, width=widths)
    return sx * z.real + 1j * sy * z.imag


def place(z, x, y=170.0):
    return complex(x, y) + 30 * z


def main() -> None:
    rng = np.random.default_rng(5)
    src = [figure(*POSES[k]) for k in KEYS]
    tgt = [figure(POSES[k][0], [1.25 * x for x in POSES[k][1][:4]] + [0.2], [0.25, 0.25, 0.2, 0.2, 0.3], 1.1, 0.9)
           for k in KEYS]
    heads = [blob([(2, 0.05, 0.0)], size=0.55, center=-1.55j) for _ in KEYS]
    frames = []
    count = 36
    for i in range(count):
        p = i / count * 3  # crouch -> takeoff -> air -> land
        a = min(int(p), 2)
        f = p - a
        ang = [(1 - f) * x + f * y for x, y in zip(POSES[KEYS[a]][0], POSES[KEYS[a + 1]][0])]
        ln = [(1 - f) * x + f * y for x, y in zip(POSES[KEYS[a]][1], POSES[KEYS[a + 1]][1])]
        height = 70 * np.sin(np.pi * min(1.0, max(0.0, (p - 0.7) / 2.1)))
        z = place(figure(ang, ln), 120 + 4.5 * i, 170 - height) * 1
        frames.append((f"frame {i + 1:02d}", [("figure", bezier_path_data(redraw(z, int(rng.integers(0, len(z))))))]))
    ink = "fill:#fdcb6e;stroke:#7a5a10;stroke-width:2"
    with open(os.path.join(HERE, "source_keys.svg"), "w") as fh:
        fh.write(layered_svg([(k, [("figure", bezier_path_data(place(z, 200)))]) for k, z in zip(KEYS, src)], styles=[ink]))
    with open(os.path.join(HERE, "source_frames.svg"), "w") as fh:
        fh.write(layered_svg(frames, styles=[ink]))
    with open(os.path.join(HERE, "target_keys.svg"), "w") as fh:
        fh.write(layered_svg([(k, [("body", bezier_path_data(place(z, 200))), ("head", bezier_path_data(place(h, 200), 24))])
                              for k, z, h in zip(KEYS, tgt, heads)],
                             styles=["fill:#a29bfe;stroke:#3d3580;stroke-width:2", "fill:#ffeaa7;stroke:#3d3580;stroke-width:2"]))


if __name__ == "__main__":
    main()
