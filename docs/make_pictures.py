"""Render the README pictures: for each example, source frames above, retargeted frames below.

    python docs/make_pictures.py     # needs inkscape on PATH and Pillow; writes docs/images/*.png

It runs each example's job into a temporary folder, so the examples' own out/ is left alone.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import tempfile

from PIL import Image

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXAMPLES = {"hop": (1, 6, 12, 18), "frog_rabbit": (1, 8, 14, 20, 27), "walker": (1, 5, 9, 13, 17),
            "jumper": (1, 10, 18, 26, 34)}


def render(svg: str, png: str, width: int = 320) -> Image.Image:
    subprocess.run(["inkscape", svg, "--export-type=png", f"--export-filename={png}", f"--export-width={width}",
                    "--export-background=white", "--export-background-opacity=1"], check=True, capture_output=True)
    return Image.open(png).convert("RGB")


def main() -> None:
    out_dir = os.path.join(ROOT, "docs", "images")
    os.makedirs(out_dir, exist_ok=True)
    for name, picks in EXAMPLES.items():
        with tempfile.TemporaryDirectory() as tmp:
            ex = os.path.join(tmp, name)
            shutil.copytree(os.path.join(ROOT, "examples", name), ex, ignore=shutil.ignore_patterns("out"))
            subprocess.run([sys.executable, "-m", "svgretarget.cli", "run", "-q", os.path.join(ex, "job.yaml")],
                           check=True)
            text = open(os.path.join(ex, "source_frames.svg")).read()
            head = text[: text.index("<g ")]
            layers = re.findall(r"<g inkscape:groupmode.*?</g>", text, re.S)
            tiles = []
            for i in picks:
                src = os.path.join(tmp, f"s{i}.svg")
                with open(src, "w") as fh:
                    fh.write(head + layers[i - 1].replace(' style="display:none"', "") + "</svg>\n")
                top = render(src, os.path.join(tmp, f"s{i}.png"))
                bottom = render(os.path.join(ex, "out", "frames", f"frame-{i:04d}.svg"), os.path.join(tmp, f"t{i}.png"))
                tiles.append((top, bottom))
            w, h = tiles[0][0].size
            sheet = Image.new("RGB", (w * len(tiles), 2 * h), "white")
            for j, (top, bottom) in enumerate(tiles):
                sheet.paste(top, (j * w, 0))
                sheet.paste(bottom, (j * w, h))
            sheet.save(os.path.join(out_dir, f"{name}.png"), optimize=True)
            print(f"docs/images/{name}.png")


if __name__ == "__main__":
    main()
