"""Real files: what the reader draws of every SVG that Debian's inkscape and adwaita-icon-theme
packages install, against Inkscape's own drawing of each. Not part of the test suite.

    python bench/corpus.py                      # every file (needs inkscape and dpkg)
    python bench/corpus.py --limit 200          # the first 200 files, for a quick look
    python bench/corpus.py --json report.json   # also every file's numbers

Each file is read as one drawing (a frame of a folder: hidden elements skipped) and written as
``inspect -o`` writes it (one black filled path per part, on the file's page). Inkscape then draws
both at the same size: the plain file, and the original with fills forced black (``fill:#000;
fill-opacity:1; stroke:none; opacity:1`` appended to the style of every element outside masks,
clip paths, markers, patterns and filters). The two alpha masks (alpha >= 50%) are compared by
IoU. Reported: the share of files at IoU >= 0.99, the worst files with what the reader left out
of them, the refused files (and whether Inkscape draws anything of them), and the read time.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from svgretarget.errors import InputError
from svgretarget.io import leftout
from svgretarget.io.inspection import plain_svg
from svgretarget.io.svgread import read_drawing
from svgretarget.io.xmlsafe import local, parse_svg

PACKAGES = ("inkscape", "adwaita-icon-theme")
#: Elements whose content keeps its own paint (it is not drawn as such).
_KEEP = {"mask", "clipPath", "marker", "pattern", "filter", "linearGradient", "radialGradient"}
FORCED = "fill:#000;fill-opacity:1;stroke:none;opacity:1"
WIDTH = 256


def corpus_files() -> list[str]:
    out = subprocess.run(["dpkg", "-L", *PACKAGES], capture_output=True, text=True, check=True).stdout
    return sorted({f for f in out.split("\n") if f.lower().endswith((".svg", ".svgz")) and os.path.isfile(f)})


def forced_black(path: str, dest: str) -> None:
    """The file with every drawn element's paint forced to black fill, no stroke."""
    import xml.etree.ElementTree as ET

    root = parse_svg(path)

    def walk(el):
        if local(el.tag) in _KEEP:
            return
        style = (el.get("style") or "").strip().rstrip(";")
        el.set("style", f"{style};{FORCED}" if style else FORCED)
        for child in el:
            if isinstance(child.tag, str):
                walk(child)

    walk(root)
    ET.ElementTree(root).write(dest, encoding="utf-8", xml_declaration=True)


def read_one(i: int, path: str, work: str) -> dict:
    row = {"file": path}
    try:
        from svgretarget.io.xmlsafe import svg_bytes

        if b"inkscape:path-effect" in svg_bytes(path):
            row["note"] = "live path effects (Inkscape computes them again on opening)"
    except InputError:
        pass
    t0 = time.perf_counter()
    try:
        drawing, page = read_drawing(path)
    except InputError as exc:
        row.update(read_ms=(time.perf_counter() - t0) * 1e3, refused=str(exc))
        drawing = None
    else:
        row.update(read_ms=(time.perf_counter() - t0) * 1e3, parts=len(drawing.parts),
                   left_out=leftout.describe(drawing.left_out))
        with open(os.path.join(work, f"{i}-ours.svg"), "w", encoding="utf-8") as fh:
            fh.write(plain_svg(page, [drawing]))
    try:
        forced_black(path, os.path.join(work, f"{i}-theirs.svg"))
    except InputError as exc:
        row["unforced"] = str(exc)
    return row


def render(jobs: list[tuple[str, str]], timeout: float, width: int = WIDTH) -> None:
    """Draw each (svg, png) with one Inkscape shell; a batch that hangs is retried file by file."""
    cmds = "".join(f"file-open:{s}; export-type:png; export-filename:{p}; export-area-page; export-background-opacity:0; "
                   f"export-width:{width}; export-do; file-close\n" for s, p in jobs)
    try:
        subprocess.run(["inkscape", "--shell"], input=cmds + "quit\n", text=True, capture_output=True,
                       timeout=timeout)
    except subprocess.TimeoutExpired:
        if len(jobs) > 1:
            for job in jobs:
                if not os.path.exists(job[1]):
                    render([job], 60, width)


def mask(png: str):
    from PIL import Image

    if not os.path.exists(png):
        return None
    with Image.open(png) as im:
        return np.asarray(im.convert("RGBA"))[..., 3] >= 128


def iou(a, b) -> float:
    if a is None or b is None or a.shape != b.shape:
        return float("nan")
    union = np.count_nonzero(a | b)
    return 1.0 if union == 0 else np.count_nonzero(a & b) / union


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--limit", type=int, default=0, help="only the first N files")
    ap.add_argument("--json", help="write every file's numbers here")
    ap.add_argument("--batch", type=int, default=40, help="files per Inkscape shell")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="Inkscape shells at once")
    ap.add_argument("--worst", type=int, default=25)
    ap.add_argument("--width", type=int, default=WIDTH, help="pixels across the page of both drawings")
    ap.add_argument("--only", default="", help="only files whose path holds this text")
    args = ap.parse_args()

    files = [f for f in corpus_files() if args.only in f]
    if args.limit:
        files = files[: args.limit]
    with tempfile.TemporaryDirectory() as work:
        rows = [read_one(i, f, work) for i, f in enumerate(files)]
        jobs = []
        for i, row in enumerate(rows):
            for side in ("ours", "theirs"):
                svg = os.path.join(work, f"{i}-{side}.svg")
                if os.path.exists(svg):
                    jobs.append((svg, os.path.join(work, f"{i}-{side}.png")))
        batches = [jobs[k:k + args.batch] for k in range(0, len(jobs), args.batch)]
        t0 = time.perf_counter()
        with ThreadPoolExecutor(args.jobs) as pool:
            list(pool.map(lambda b: render(b, 30 + 5 * len(b), args.width), batches))
        render_s = time.perf_counter() - t0
        for i, row in enumerate(rows):
            theirs = mask(os.path.join(work, f"{i}-theirs.png"))
            row["inkscape_draws"] = bool(theirs is not None and theirs.any())
            if "refused" not in row:
                row["iou"] = iou(mask(os.path.join(work, f"{i}-ours.png")), theirs)

    read = [r for r in rows if "refused" not in r]
    refused = [r for r in rows if "refused" in r]
    compared = [r for r in read if not np.isnan(r["iou"])]
    good = [r for r in compared if r["iou"] >= 0.99]
    ms = [r["read_ms"] for r in rows]
    print(f"# Corpus: {len(rows)} SVG files of {', '.join(PACKAGES)}, drawn {args.width} px across\n")
    only = [r for r in refused if "no drawable paths (left out" in r["refused"]]
    blank = [r for r in refused if r not in only and not r["inkscape_draws"]]
    faults = [r for r in refused if r not in only and r["inkscape_draws"]]
    print(f"- read: {len(read)}, refused: {len(refused)}: {len(only)} hold nothing but what is left out "
          f"by design, {len(blank)} that Inkscape draws nothing of either, {len(faults)} refused that "
          f"Inkscape draws")
    print(f"- compared with Inkscape: {len(compared)} (not drawn by one side: {len(read) - len(compared)})")
    share = len(good) / len(rows) if rows else 0.0
    print(f"- IoU >= 0.99: {len(good)} of {len(rows)} files = {100 * share:.1f}% "
          f"(of the compared: {100 * len(good) / max(len(compared), 1):.1f}%)")
    print(f"- read time per file: median {statistics.median(ms):.1f} ms, 90th percentile "
          f"{np.percentile(ms, 90):.1f} ms, max {max(ms):.0f} ms; Inkscape drawing {render_s:.0f} s\n")
    print(f"## Worst {args.worst} files\n")
    print("| IoU | file | left out, notes |\n| ---: | --- | --- |")
    for r in sorted(compared, key=lambda r: r["iou"])[: args.worst]:
        why = "; ".join(x for x in (r["left_out"], r.get("note")) if x) or "-"
        print(f"| {r['iou']:.3f} | {r['file']} | {why} |")
    uncompared = [r for r in read if np.isnan(r["iou"])]
    if uncompared:
        print("\n## Not compared (a side was not drawn)\n")
        for r in uncompared:
            print(f"- {r['file']}")
    if refused:
        print("\n## Refused\n")
        for r in faults + only + blank:
            print(f"- {r['refused']} (Inkscape draws it: {'yes' if r['inkscape_draws'] else 'no'})")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    sys.exit(main())
