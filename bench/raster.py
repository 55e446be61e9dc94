"""Raster sources: decoding (GIF, MP4) and tracing speed per frame, tracing accuracy, and memory
while streaming a long clip. Not part of the test suite.

    python bench/raster.py                 # 200 frames at 512 x 512
    python bench/raster.py --frames 2000   # a longer clip (memory stays flat)
    python bench/raster.py --job 10000 --size 256   # the job as a process on a 10,000-frame MP4: peak RSS

Frames are a star-shaped figure of known outline, moving and turning, drawn with exact
anti-aliasing (16 x 16 samples a pixel); one core (BLAS and ffmpeg threads are not counted on:
ffmpeg decodes in its own process).
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
from test_raster import coverage, paint, star, to_polygon_distance  # noqa: E402

from svgretarget.io.frames import open_frames  # noqa: E402
from svgretarget.io.tracing import TraceSettings, trace_pixels  # noqa: E402


def figure(i: int, size: int) -> np.ndarray:
    c = size / 2
    poly = star(cx=c + 0.15 * size * np.cos(i / 7), cy=c + 0.1 * size * np.sin(i / 5), r=0.25 * size,
                a=0.06 * size * (1 + 0.3 * np.sin(i / 3)))
    t = i / 11
    rot = np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]])
    return (poly - c) @ rot.T + c


def rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def job_memory(frames: int, size: int) -> None:
    """``svgretarget run`` as a process on an H.264 clip of ``frames`` frames (keys
    ``{frames: [1, 6, 11]}``, output a motion file): peak RSS of the process, by ``/usr/bin/time``."""
    import subprocess

    import imageio.v2 as iio

    from svgretarget.testing import bezier_path_data, layered_svg

    unique = min(frames, 50)
    polys = [figure(i, size) for i in range(unique)]
    images = [paint(coverage(p, size, size, 4)) for p in polys]
    with tempfile.TemporaryDirectory() as d:
        w = iio.get_writer(f"{d}/clip.mp4", fps=24, quality=8, macro_block_size=16)
        for i in range(frames):
            w.append_data(images[i % unique])
        w.close()
        # a target of three poses: the figure's own outlines at the key frames, made wider
        tk = [(f"k{i}", [("body", bezier_path_data(complex(size / 2, size / 2) + 1.2 * (z - size / 2)))])
              for i, z in ((i, polys[i][:, 0] + 1j * polys[i][:, 1]) for i in (0, 5, 10))]
        with open(f"{d}/tk.svg", "w") as fh:
            fh.write(layered_svg(tk, size, size))
        with open(f"{d}/job.yaml", "w") as fh:
            fh.write("source: {keys: {frames: [1, 6, 11]}, frames: clip.mp4}\ntarget: {keys: tk.svg}\n"
                     "output: {motion: motion.json}\n")
        exe = os.path.join(os.path.dirname(sys.executable), "svgretarget")
        t0 = time.perf_counter()
        subprocess.run(["/usr/bin/time", "-f", "%M", "-o", f"{d}/rss", exe, "run", "-q", f"{d}/job.yaml"], check=True)
        wall = time.perf_counter() - t0
        with open(f"{d}/rss") as fh:
            rss = int(fh.read().split()[-1]) / 1024
        print(f"job on a {frames}-frame {size}x{size} H.264 clip: peak RSS {rss:.0f} MiB, {wall:.0f} s")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=200)
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--job", type=int, metavar="FRAMES", help="only the job's peak memory on a clip of FRAMES frames")
    args = ap.parse_args()
    if args.job:
        return job_memory(args.job, args.size)
    import imageio.v2 as iio
    import imageio.v3 as iio3

    n, size = args.frames, args.size
    unique = min(n, 50)  # the clip loops over 50 drawn frames (drawing them is the slow part)
    polys = [figure(i, size) for i in range(unique)]
    images = [paint(coverage(p, size, size, 8)) for p in polys]
    s = TraceSettings()
    # tracing (after a warm-up: the first frames pay for imports and caches)
    for i in range(10):
        trace_pixels(images[i % unique], s, "warm-up")
    t0 = time.perf_counter()
    for i in range(n):
        trace_pixels(images[i % unique], s, "bench")
    trace_s = (time.perf_counter() - t0) / n
    errs = [to_polygon_distance(trace_pixels(images[i], s, "bench")[0].contours[0], polys[i])[0]
            for i in range(unique)]
    t0 = time.perf_counter()
    for i in range(n):
        trace_pixels(images[i % unique], TraceSettings(smooth=False), "bench")
    trace_raw = (time.perf_counter() - t0) / n
    print(f"tracing {size}x{size}: {trace_s * 1e3:.2f} ms a frame ({1 / trace_s:.0f} frames/s), "
          f"without smoothing {trace_raw * 1e3:.2f} ms; mean error {np.mean(errs):.4f} px "
          f"(worst frame {np.max(errs):.4f})")
    with tempfile.TemporaryDirectory() as tmp:
        gif, mp4 = os.path.join(tmp, "c.gif"), os.path.join(tmp, "c.mp4")
        iio3.imwrite(gif, np.stack([images[i % unique] for i in range(min(n, 200))]), duration=40, loop=0)
        w = iio.get_writer(mp4, fps=24, quality=8, macro_block_size=16)
        for i in range(n):
            w.append_data(images[i % unique])
        w.close()
        for name, path in (("GIF", gif), ("MP4", mp4)):
            t0 = time.perf_counter()
            src = open_frames(path)
            t_open = time.perf_counter() - t0
            t0 = time.perf_counter()
            count = sum(1 for _ in src)
            dec = (time.perf_counter() - t0) / count
            t0 = time.perf_counter()
            traced = []
            for j, f in enumerate(src):
                z = trace_pixels(f.pixels, s, f.where)[0].contours[0]
                if j < unique:
                    traced.append(z)
            both = (time.perf_counter() - t0) / count
            errs = [to_polygon_distance(z, polys[j])[0] for j, z in enumerate(traced)]
            print(f"{name} ({count} frames): open {t_open * 1e3:.0f} ms, decode {dec * 1e3:.2f} ms a frame, "
                  f"decode + trace {both * 1e3:.2f} ms a frame; traced mean error {np.mean(errs):.4f} px")
        print(f"peak RSS {rss_mb():.0f} MB")


if __name__ == "__main__":
    main()
