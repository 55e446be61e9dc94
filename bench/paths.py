"""Paths an artist can edit: Bézier nodes of the output against the target keys, per part.

    python bench/paths.py              # every example, the default tolerance
    python bench/paths.py --tolerance 0.05 hop walker

Runs each example's job in process, with the outputs in a temporary folder, and prints a markdown
table per part: the nodes of the part in the target keys (segment ends of the artist's path data,
the mean over the keys), the nodes of the output frames, their ratio, the mean and the largest
deviation of the Béziers from the retargeted outline (the fitted sample contour, N points per
contour, its Fourier series evaluated at 4N points), and the smooth / cusp nodes of the output.
The deviation is measured both ways: each point of the outline to the nearest point of the
Béziers (mean and max), and each point of the Béziers (64 per segment) to the outline (max). Then the size of one output frame file
against one key's drawing.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import platform
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXAMPLES = ("hop", "jumper", "walker", "frog_rabbit")


def _key_nodes(path: str) -> dict:
    """Nodes (segment ends) per part label, a list over the keys (layers) of the target file."""
    from defusedxml import ElementTree as ET

    from svgretarget.io.pathdata import parse
    from svgretarget.io.geometry import shape_to_d

    ink = "{http://www.inkscape.org/namespaces/inkscape}"
    out: dict = {}
    root = ET.parse(path).getroot()
    for g in root.iter("{http://www.w3.org/2000/svg}g"):
        if g.get(ink + "groupmode") != "layer":
            continue
        for el in g.iter():
            tag = el.tag.split("}")[-1]
            if tag not in ("path", "rect", "circle", "ellipse", "polygon", "polyline", "line"):
                continue
            d = el.get("d") if tag == "path" else shape_to_d(tag, el.get)
            if not d:
                continue
            label = el.get(ink + "label") or el.get("id")
            n = 0
            for segs, closed in parse(d):
                n += len(segs) + (0 if closed else 1)
            out.setdefault(label, []).append(n)
    return out


def _nodes_of(contours, closed) -> int:
    return sum(z.shape[0] + (0 if c else 1) for z, c in zip(contours, closed or (True,) * len(contours)))


def _deviation(ctrl: np.ndarray, samples: np.ndarray) -> tuple[np.ndarray, float]:
    """Distances of the samples (M,) to the Béziers (S, 4) of one closed contour, and the largest
    distance of the Béziers' points to the sample polygon."""
    from svgretarget.core.curves import bezier_points

    pts = bezier_points(ctrl, np.linspace(0, 1, 65)[:-1]).ravel()  # (S * 64,) dense polyline, closed
    a, b = pts, np.roll(pts, -1)
    d1 = _to_polyline(samples, a, b)
    d2 = _to_polyline(pts, samples, np.roll(samples, -1))
    return d1, float(d2.max())


def _to_polyline(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of each point ``p`` to the nearest segment ``a``-``b`` (in blocks, to keep memory flat)."""
    out = np.empty(p.shape[0])
    ab = b - a
    ll = np.maximum(np.abs(ab) ** 2, 1e-300)
    for s in range(0, p.shape[0], 256):
        q = p[s:s + 256, None]
        t = np.clip(((q - a) * np.conj(ab)).real / ll, 0, 1)
        out[s:s + 256] = np.min(np.abs(q - (a + t * ab)), axis=1)
    return out


def _run(name: str, tolerance: float | None, tmp: str):
    from svgretarget.config import load_job
    from svgretarget.pipeline import ROW_FIELDS, Job, run_from

    spec = load_job(os.path.join(ROOT, "examples", name, "job.yaml"))
    out = dataclasses.replace(spec.output, frames=os.path.join(tmp, "frames"), animation=None,
                              layered=os.path.join(tmp, "layered.svg"), lottie=None, motion=None, video=None,
                              png=None)
    steps = list(spec.pipeline)
    if tolerance is not None:
        for i, s in enumerate(steps):
            if s.use == "write":
                steps[i] = dataclasses.replace(s, config=dataclasses.replace(s.config, tolerance=tolerance))
    spec = dataclasses.replace(spec, output=out, pipeline=tuple(steps), force=True)
    write = [s for s in spec.pipeline if s.use == "write"][0]
    capture = dataclasses.replace(spec, pipeline=tuple(s for s in spec.pipeline if s.use != "write"))
    job = run_from(Job(spec=capture), keep=ROW_FIELDS)
    job = dataclasses.replace(job, spec=spec)
    t0 = time.perf_counter()
    write.stage(write.config)(job)  # the write stage lets go of the rows of the job it is given, not of ours
    return spec, job, time.perf_counter() - t0


def rows_for(name: str, tolerance: float | None) -> tuple[list, dict]:
    from svgretarget.outputs import output_frames

    with tempfile.TemporaryDirectory() as tmp:
        spec, job, seconds = _run(name, tolerance, tmp)
        config = [s for s in spec.pipeline if s.use == "write"][0].config
        frames = output_frames(job, config)
        keys = _key_nodes(spec.target.keys)
        frame_files = sorted(os.listdir(os.path.join(tmp, "frames")))
        frame_files = [f for f in frame_files if f.endswith(".svg")]
        size = np.mean([os.path.getsize(os.path.join(tmp, "frames", f)) for f in frame_files])
        layered = open(os.path.join(tmp, "layered.svg"), encoding="utf-8").read()
        key_size = _key_size(spec.target.keys)
    rows = []
    c = 0
    from svgretarget.core.fourier import contour
    for j, part in enumerate(frames[0]):
        closed = part.closed or (True,) * len(part.contours)
        d_all, worst = [], 0.0
        for k, is_closed in enumerate(closed):
            for f, fr in enumerate(frames):
                ctrl = fr[j].contours[k]
                samples = contour(job.result_desc[f, c + k], 4 * job.result_desc.shape[-1])
                if not is_closed:  # out and back: the output is the first half
                    ctrl = np.concatenate([ctrl, ctrl[::-1, ::-1]])
                elif job.target_layout[j].reversed[k]:
                    ctrl = ctrl[::-1, ::-1]
                d, w = _deviation(ctrl, samples)
                d_all.append(d)
                worst = max(worst, w, float(d.max()))
        c += len(closed)
        key = keys.get(part.label, [0])
        kn = float(np.mean(key))
        on = _nodes_of(part.contours, part.closed)
        types = getattr(part, "nodetypes", "") or ""
        rows.append(dict(example=name, part=part.label, key=kn, out=on, ratio=on / kn if kn else float("nan"),
                         mean=float(np.mean(np.concatenate(d_all))), max=worst,
                         cusps=types.count("c"), smooth=types.count("s")))
    return rows, dict(example=name, frame_bytes=size, key_bytes=key_size, seconds=seconds,
                      nodetypes=layered.count("sodipodi:nodetypes"))


def _key_size(path: str) -> float:
    """Bytes of one key: the file's size over its layers."""
    text = open(path, encoding="utf-8").read()
    return len(text.encode("utf-8")) / max(1, text.count('inkscape:groupmode="layer"'))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("examples", nargs="*", default=list(EXAMPLES))
    p.add_argument("--tolerance", type=float, default=None, help="write.tolerance (default: the stage's)")
    args = p.parse_args(argv)
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}, {platform.machine()}, "
          f"{os.cpu_count()} cores; tolerance {args.tolerance or 'default'}\n")
    print("| example | part | key nodes | output nodes | ratio | mean dev (px) | max dev (px) | smooth / cusp |")
    print("|---|---|---:|---:|---:|---:|---:|---|")
    files = []
    for name in args.examples:
        rows, info = rows_for(name, args.tolerance)
        files.append(info)
        for r in rows:
            print(f"| {r['example']} | {r['part']} | {r['key']:g} | {r['out']} | {r['ratio']:.2f} | "
                  f"{r['mean']:.4f} | {r['max']:.3f} | {r['smooth']} / {r['cusps']} |")
    print("\n| example | bytes per output frame | bytes per key | ratio |")
    print("|---|---:|---:|---:|")
    for f in files:
        print(f"| {f['example']} | {f['frame_bytes']:.0f} | {f['key_bytes']:.0f} | "
              f"{f['frame_bytes'] / f['key_bytes']:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
