"""Regenerate the frog-to-rabbit example: a frog (a body and two pupils) hops in 3 key poses; a
rabbit with ears, an eye and a tail hops the same way. The frog's three parts are captured
together. Run from the repository root: ``python examples/frog_rabbit/make_example.py``.
"""

from __future__ import annotations

import os

import numpy as np

from svgretarget.testing import bezier_path_data, blob, layered_svg, limbs_outline, redraw

HERE = os.path.dirname(os.path.abspath(__file__))
KEYS = ["sit", "crouch", "leap"]
DEG = np.pi / 180
GROUND = 230


def squash(z, sx, sy):
    return sx * z.real + 1j * sy * z.imag


def frog(pose):
    """Body outline and two pupils (on the eye bumps)."""
    # y points down in SVG: -90 degrees is up
    eyes = [-118 * DEG, -62 * DEG]
    if pose == "sit":
        legs, lengths, widths, (sx, sy), turn = [150 * DEG, 30 * DEG], [0.5, 0.5, 0.45, 0.45], [0.2, 0.2, 0.35, 0.35], (1.25, 0.8), 0
    elif pose == "crouch":
        legs, lengths, widths, (sx, sy), turn = [165 * DEG, 15 * DEG], [0.45, 0.45, 0.6, 0.6], [0.19, 0.19, 0.3, 0.3], (1.45, 0.62), 0
    else:
        legs, lengths, widths, (sx, sy), turn = [160 * DEG, 120 * DEG], [0.45, 0.45, 1.1, 0.5], [0.18, 0.18, 0.22, 0.3], (1.1, 0.85), -15
    body = squash(limbs_outline(eyes + legs, lengths, width=widths), sx, sy)
    pupils = [blob([], size=0.16, center=squash(1.32 * np.exp(1j * a), sx, sy)) for a in eyes]
    rot = np.exp(1j * turn * DEG)
    return [rot * body] + [rot * p for p in pupils]


def rabbit(pose):
    ears = {"sit": [-100 * DEG, -80 * DEG], "crouch": [-110 * DEG, -90 * DEG], "leap": [-150 * DEG, -130 * DEG]}[pose]
    legs = {"sit": [140 * DEG, 40 * DEG], "crouch": [160 * DEG, 20 * DEG], "leap": [165 * DEG, 125 * DEG]}[pose]
    length = {"sit": [1.3, 1.3, 0.35, 0.35], "crouch": [1.1, 1.1, 0.5, 0.5], "leap": [1.2, 1.2, 0.9, 0.4]}[pose]
    z = limbs_outline(ears + legs, length, width=[0.1, 0.1, 0.3, 0.3])
    sx, sy = {"sit": (1.0, 0.9), "crouch": (1.25, 0.7), "leap": (1.05, 0.9)}[pose]
    z = squash(z, sx, sy)
    eye = blob([], size=0.12, center=complex(0.35 * sx, -0.35 * sy))
    tail = blob([], size=0.22, center=complex(-1.05 * sx, 0.1 * sy))
    if pose == "leap":
        z, eye, tail = (w * np.exp(-1j * 15 * DEG) for w in (z, eye, tail))
    return z, eye, tail


def place(z, x=80.0, scale=40.0):
    return complex(x, GROUND - 50) + scale * z


def motion(count=30):
    """Per frame: weights (sit, crouch, leap), horizontal position, height."""
    out = []
    for i in range(count):
        p = i / count
        if p < 0.25:  # sit to crouch
            a = p / 0.25
            w = [1 - a, a, 0]
            h = 0.0
        elif p < 0.75:  # leap through the air
            a = (p - 0.25) / 0.5
            lift = np.sin(np.pi * a)
            w = [0.0, max(0.0, 1 - 3 * a), min(1.0, 3 * a)] if a < 1 / 3 else [a - 1 / 3, 0.0, 1 - (a - 1 / 3)]
            h = 90 * lift
        else:  # land and settle
            a = (p - 0.75) / 0.25
            w = [1 - 0.5 * (1 - a), 0.5 * (1 - a), 0.0]
            h = 0.0
        w = np.clip(np.array(w, dtype=float), 0, None)
        out.append((w / w.sum(), 80 + 240 * p, h))
    return out


def main() -> None:
    src = [frog(k) for k in KEYS]
    tgt = [rabbit(k) for k in KEYS]
    rng = np.random.default_rng(3)
    frames = []
    names = ["body", "left-pupil", "right-pupil"]
    for i, (w, x, h) in enumerate(motion()):
        parts = []
        for name, shapes in zip(names, zip(*src)):
            z = place(sum(wi * k for wi, k in zip(w, shapes)), x) - 1j * h
            parts.append((name, bezier_path_data(redraw(z, int(rng.integers(0, len(z)))), 48 if name == "body" else 16)))
        frames.append((f"frame {i + 1:02d}", parts))
    green = ["fill:#6ab04c;stroke:#2d5a1d;stroke-width:2", "fill:#1e272e", "fill:#1e272e"]
    with open(os.path.join(HERE, "source_keys.svg"), "w") as fh:
        fh.write(layered_svg([(k, [(name, bezier_path_data(place(z), 48 if name == "body" else 16))
                                   for name, z in zip(names, parts)]) for k, parts in zip(KEYS, src)], styles=green))
    with open(os.path.join(HERE, "source_frames.svg"), "w") as fh:
        fh.write(layered_svg(frames, styles=green))
    with open(os.path.join(HERE, "target_keys.svg"), "w") as fh:
        fh.write(layered_svg([(k, [("body", bezier_path_data(place(b))), ("tail", bezier_path_data(place(t), 16)),
                                   ("eye", bezier_path_data(place(e), 16))]) for k, (b, e, t) in zip(KEYS, tgt)],
                             styles=["fill:#f5f0e6;stroke:#5b4a3a;stroke-width:2", "fill:#ffffff;stroke:#5b4a3a;stroke-width:1.5",
                                     "fill:#3a2a1a"]))


if __name__ == "__main__":
    main()
