"""Regenerate the `clip` example: the `hop` example's source frames drawn to an animated GIF, and
the target (the hop example's ghost) drawn into the key-pose file that ``svgretarget keys`` wrote.

Run from the repository root, in two steps around the key suggestion::

    python examples/clip/make_example.py clip                  # hop.gif
    svgretarget keys examples/clip/hop.gif -k 3 -o examples/clip/key_poses.svg
    python examples/clip/make_example.py draw                  # target_keys.svg

``draw`` stands in for the artist: into each pose layer's ``draw`` sublayer it puts the ghost in
that frame's pose, which the hop example knows exactly (the frame's blend of the ghost's keys,
moved by the frame's similarity), then moved as the guide was: by the similarity that aligns
the frame to the first chosen one (``svgretarget.keys.key_similarities``, the one the job's
``source.keys: {frames: [...]}`` applies). It leaves the guide sublayer as it is.
"""

from __future__ import annotations

import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "hop"))

import make_example as hop  # noqa: E402

from svgretarget.testing import bezier_path_data  # noqa: E402

FPS = 12


def make_clip(path: str = os.path.join(HERE, "hop.gif")) -> None:
    """Each layer of hop/source_frames.svg drawn by the project's renderer, as one GIF (Pillow: the
    same bytes each run)."""
    from PIL import Image

    from svgretarget.io.render import rasterise
    from svgretarget.io.svgout import OutPart, frame_svg
    from svgretarget.io.svgread import read_layers

    doc = read_layers(os.path.join(HERE, "..", "hop", "source_frames.svg"))
    images = []
    for d in doc.layers:
        parts = [OutPart(p.label, tuple(p.contours), (("fill", "#4a90d9"),), p.closed) for p in d.parts]
        images.append(Image.fromarray(rasterise(frame_svg(doc.page, parts))).quantize(16, dither=0))
    images[0].save(path, save_all=True, append_images=images[1:], duration=round(1000 / FPS), loop=0,
                   optimize=False)


def draw(keys: str = os.path.join(HERE, "key_poses.svg"), out: str = os.path.join(HERE, "target_keys.svg")) -> None:
    """The key-pose file with the ghost (body and eye) drawn in each empty ``draw`` sublayer."""
    with open(keys, encoding="utf-8") as fh:
        # drawn in, the file is the artist's: svgretarget's seal (its last line) no longer holds
        text = re.sub(r"<!-- svgretarget sha256:[0-9a-f]{64} -->\n\Z", "", fh.read())
    from svgretarget.io.frames import open_frames
    from svgretarget.keys import key_similarities
    from svgretarget.stages.trace import TraceConfig, trace_frame

    truth = hop.truth()
    chosen = [int(n) for n in re.findall(r'inkscape:label="key \d+: frame (\d+)', text)]
    # the chosen frames as the job reads them (traced with the trace stage's defaults)
    picked = open_frames(os.path.join(HERE, "hop.gif"), True).pick([n - 1 for n in chosen])
    scale, move = key_similarities([trace_frame(d, TraceConfig().settings()) for d in picked])

    def fill(m):
        i = int(m.group(2))  # "draw: target key K" of the layer "key K: frame N"
        body, eye = (scale[i - 1] * z + move[i - 1] for z in truth[chosen[i - 1] - 1])
        return (f'{m.group(1)}>\n      <path id="key-{i}-body" inkscape:label="body" '
                f'style="fill:#f2f2f2;stroke:#333333;stroke-width:2" d="{bezier_path_data(body)}"/>\n'
                f'      <path id="key-{i}-eye" inkscape:label="eye" style="fill:#222222" '
                f'd="{bezier_path_data(eye, 16)}"/>\n    </g>')

    text, n = re.subn(r'(<g inkscape:groupmode="layer" id="key-\d+-draw" inkscape:label="draw: target key (\d+)")/>',
                      fill, text)
    if not n:
        raise SystemExit(f"{keys}: no empty 'draw' sublayers")
    with open(out, "w", encoding="utf-8") as fh:
        fh.write(text)


if __name__ == "__main__":
    {"clip": make_clip, "draw": draw}[sys.argv[1] if len(sys.argv) > 1 else "clip"]()
