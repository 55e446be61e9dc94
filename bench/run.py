"""Ground-truth benchmark: accuracy and speed by case and method. Not part of the test suite.

    python bench/run.py            # the full table (a few minutes on 2 cores)
    python bench/run.py --quick    # fewer frames
    python bench/run.py --end-to-end [--frames 20000 --runs 1]   # the job as a process alone

Prints a markdown table: mean, 90th percentile and max symmetric chamfer error as % of the true
target's bounding-box diagonal, the frames above twice the median, the flips (fitted rotation more
than 30 deg from the truth), capture speed (frames per second of sample .. retarget, in process),
and peak traced memory; then the end-to-end timing of a 1000-frame job as a process, with a
profile per stage. Cases are built in code with fixed seeds (svgretarget.testing and below); their
frames are independent poses (a random similarity each), the construction the method assumes.
bench/tracking.py has the sequences it did not shape (real fonts, uneven correspondence,
near-symmetric bodies).
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import tempfile
import time
import tracemalloc

import numpy as np

from metrics import fitted_rotation, sequence_metrics  # noqa: E402  (bench/metrics.py)
from svgretarget.api import capture_retarget
from svgretarget.core.contour import resample
from svgretarget.testing import (Frame, Scenario, bezier_path_data, blob_scenario, layered_svg, limbs_outline,
                                 make_frame, redraw, scenario_error)

METHODS = {
    "nearest": dict(stages=("sample", "register", "fourier", "nearest", "retarget")),
    "single": dict(stages=("sample", "register", "fourier", "single", "retarget")),
    "paper (bbox, per key)": dict(stages=("sample", "register", "bbox", "multiscale", "retarget"),
                                  options={"multiscale": {"joint": False}}),
    "joint + reparametrise": dict(stages=("sample", "register", "fourier", "multiscale", "retarget"),
                                  options={"multiscale": {"reparametrise": 2}, "register": {"emphasis": 2}}),
    "default (joint, tracked)": dict(stages=("sample", "register", "fourier", "multiscale", "retarget")),
}


def articulated(frames, seed, noise=0.0):
    """Keys at limb angles; frames at angles in between (poses, not blends of the keys)."""
    rng = np.random.default_rng(seed)
    key_angles = [np.radians([30, 150, 250, 290]), np.radians([70, 110, 230, 310]), np.radians([10, 170, 270, 270])]
    src_len, tgt_len = [0.8, 0.8, 0.6, 0.6], [1.1, 1.1, 0.4, 0.4]
    src = [limbs_outline(a, src_len) for a in key_angles]
    tgt = [[limbs_outline(a, tgt_len, width=0.25) * (1 + 0.2j)] for a in key_angles]
    out, truths = [], []
    for _ in range(frames):
        w = rng.dirichlet(np.ones(3))
        ang = sum(wi * a for wi, a in zip(w, key_angles))
        s = rng.uniform(0.5, 2) * np.exp(1j * rng.uniform(-np.pi, np.pi))
        tr = complex(*rng.uniform(-5, 5, 2))
        z = s * limbs_outline(ang, src_len) + tr
        if noise:
            z = z + noise * abs(s) * (rng.normal(size=z.shape) + 1j * rng.normal(size=z.shape))
        out.append(Frame(w, complex(s), tr, z))  # the similarity it was drawn with: the true rotation
        truths.append([s * limbs_outline(ang, tgt_len, width=0.25) * (1 + 0.2j) + tr])
    return Scenario(src, tgt, out, truths)


def limb_blends(frames, seed):
    """Bodies with limbs of changing length, frames as blends of the keys."""
    rng = np.random.default_rng(seed)
    angles = np.radians([40, 140, 250, 290])
    lens = [[0.8, 0.5, 0.6, 0.6], [0.3, 0.9, 0.7, 0.2], [0.6, 0.6, 0.2, 0.9], [0.9, 0.2, 0.5, 0.5]]
    src = [limbs_outline(angles, l) for l in lens]
    tgt = [[limbs_outline(angles, [1.3 * x for x in l], width=0.25)] for l in lens]
    out, truths = [], []
    for _ in range(frames):
        w = rng.dirichlet(np.ones(4))
        s = rng.uniform(0.5, 2) * np.exp(1j * rng.uniform(-np.pi, np.pi))
        t = complex(*rng.uniform(-5, 5, 2))
        out.append(make_frame(src, w, s, t))
        truths.append([make_frame([k[0] for k in tgt], w, s, t).outline])
    return Scenario(src, tgt, out, truths)


def noisy(scenario, sigma, seed):
    rng = np.random.default_rng(seed)
    frames = []
    for f in scenario.frames:
        z = f.outline + sigma * abs(f.scale) * (rng.normal(size=f.outline.shape) + 1j * rng.normal(size=f.outline.shape))
        frames.append(Frame(f.weights, f.scale, f.translation, z))
    return Scenario(scenario.source_keys, scenario.target_keys, frames, scenario.truths)


def cases(frames):
    return {
        "blobs, 3 keys": blob_scenario(keys=3, frames=frames, seed=1),
        "blobs, 5 keys": blob_scenario(keys=5, frames=frames, seed=2),
        "limbs (blends)": limb_blends(frames, 3),
        "articulated poses": articulated(frames, 4),
        "noisy frames (1%)": noisy(blob_scenario(keys=3, frames=frames, seed=5), 0.01, 5),
        "multi-part target": blob_scenario(keys=3, frames=frames, seed=6, parts=3),
    }


def redrawn(scenario, seed):
    """The frames drawn from random start points, directions and sample counts."""
    rng = np.random.default_rng(seed)
    out = []
    for f in scenario.frames:
        z = f.outline if isinstance(f.outline, np.ndarray) else f.outline[0]
        z = redraw(z, int(rng.integers(0, len(z))), bool(rng.integers(0, 2)))
        out.append(resample(z, int(rng.integers(300, 5000))))
    return out


def measure(scenario, frames_in, method):
    spec = METHODS[method]
    tracemalloc.start()
    t0 = time.perf_counter()
    job = capture_retarget(scenario.source_keys, frames_in, scenario.target_keys, spec["stages"], spec.get("options"))
    dt = time.perf_counter() - t0
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    err = scenario_error(job.result, scenario.truths)
    return err, len(frames_in) / dt, peak / 2**20, job


def end_to_end(frames=1000, keys=6, workers=(1, 2), runs=5):
    """A job of ``frames`` frames, K = 6, N = 256, run as a process: wall time, peak RSS and a
    stage profile. Each run writes into an empty output folder (a first run: every file is new);
    one more run writes over the outputs of the one before (``--force``)."""
    import shutil

    sc = blob_scenario(keys=keys, frames=frames, seed=1)
    rng = np.random.default_rng(1)
    place = lambda z: 200 + 150j + 60 * z  # noqa: E731
    with tempfile.TemporaryDirectory() as d:
        with open(f"{d}/sk.svg", "w") as fh:
            fh.write(layered_svg([(f"k{i}", [("body", bezier_path_data(place(z)))]) for i, z in enumerate(sc.source_keys)]))
        with open(f"{d}/tk.svg", "w") as fh:
            fh.write(layered_svg([(f"k{i}", [("body", bezier_path_data(place(z[0])))]) for i, z in enumerate(sc.target_keys)]))
        with open(f"{d}/fr.svg", "w") as fh:
            fh.write(layered_svg([(f"f{i}", [("body", bezier_path_data(place(redraw(
                f.outline, int(rng.integers(0, 4096)), bool(rng.integers(0, 2))))))]) for i, f in enumerate(sc.frames)]))
        del sc
        with open(f"{d}/job.yaml", "w") as fh:
            fh.write("source: {keys: sk.svg, frames: fr.svg}\ntarget: {keys: tk.svg}\n"
                     "output: {frames: out, animation: anim.svg}\n")
        exe = os.path.join(os.path.dirname(sys.executable), "svgretarget")

        def once(w, fresh):
            if fresh:
                shutil.rmtree(f"{d}/out", ignore_errors=True)
                if os.path.exists(f"{d}/anim.svg"):
                    os.unlink(f"{d}/anim.svg")
            os.sync()  # the file system's work for the run before is not this run's
            t0 = time.perf_counter()
            subprocess.run(["/usr/bin/time", "-f", "%M %U %S", "-o", f"{d}/rss", exe, "run", "-q", "--force",
                            "--workers", str(w), f"{d}/job.yaml"], check=True)
            wall = time.perf_counter() - t0
            with open(f"{d}/rss") as fh:
                rss, user, system = fh.read().split()[-3:]
            # MiB of the largest process; CPU seconds of all of them
            return wall, int(rss) / 1024, float(user) + float(system)

        walls = {}
        for w in workers:
            fresh = [once(w, True) for _ in range(runs)]
            walls[w] = ([t for t, _, _ in fresh], max(m for _, m, _ in fresh), once(w, False)[0],
                        [c for _, _, c in fresh])
        # the stages' times in one process, the least of three runs each (the first run pays
        # for what later ones find cached)
        code = ("import dataclasses,json;from svgretarget.config import load_job;"
                "from svgretarget.pipeline import run;s=dataclasses.replace(load_job(%r),force=True,workers=1);"
                "logs=[run(s).log for _ in range(3)];"
                "print(json.dumps([[n,min(dict(l)[n] for l in logs)] for n,_ in logs[0]]))" % f"{d}/job.yaml")
        import json

        shutil.rmtree(f"{d}/out", ignore_errors=True)
        os.unlink(f"{d}/anim.svg")
        log = json.loads(subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                                        text=True).stdout)
        size = os.path.getsize(f"{d}/fr.svg")
    return walls, log, size


def _end_to_end_report(frames, runs):
    walls, log, size = end_to_end(frames, runs=runs)
    print(f"{frames} frames, K = 6, N = 256 ({size / 2**20:.1f} MiB of frames), as a process:")
    for w, (times, rss, over, cpu) in walls.items():
        print(f"--workers {w}: best {min(times):.2f} s, median {sorted(times)[len(times) // 2]:.2f} s of "
              f"{len(times)} first runs ({', '.join(f'{t:.2f}' for t in times)}); CPU median "
              f"{sorted(cpu)[len(cpu) // 2]:.2f} s; over the outputs of a run before: {over:.2f} s; "
              f"peak RSS {rss:.0f} MiB (largest process)")
    print("stage profile, one worker, least of 3 runs (s): " + ", ".join(f"{n} {s:.3f}" for n, s in log))
    core = dict(log)["fourier"] + dict(log)["multiscale"]
    print(f"capture core (fourier + multiscale), one worker: {core:.3f} s, {frames / core:.0f} frames/s")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--frames", type=int, default=None)
    ap.add_argument("--end-to-end", action="store_true", help="only the end-to-end job as a process "
                                                               "(1000 frames, or --frames)")
    ap.add_argument("--runs", type=int, default=5, help="first runs per worker count, end to end")
    args = ap.parse_args()
    if args.end_to_end:
        _end_to_end_report(args.frames or 1000, args.runs)
        return
    frames = args.frames or (30 if args.quick else 100)
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
          f"numpy {np.__version__}")
    print(f"frames per case: {frames}; frames redrawn from random start points, directions and "
          "sample counts\n")
    print("| case | method | mean % | p90 % | max % | > 2x median | flips | capture fps | peak MiB |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
    for name, sc in cases(frames).items():
        frames_in = redrawn(sc, 7)
        true_rot = np.angle([f.scale for f in sc.frames])
        for method in METHODS:
            err, fps, peak, job = measure(sc, frames_in, method)
            m = sequence_metrics(err, fitted_rotation(job, "blend"), true_rot)
            print(f"| {name} | {method} | {m.mean:.3f} | {m.p90:.3f} | {m.max:.3f} | {m.above_2x_median} | "
                  f"{m.flips} | {fps:.0f} | {peak:.0f} |")
    # invariance: the same frames drawn twice differently
    sc = blob_scenario(keys=3, frames=frames, seed=9)
    a = measure(sc, redrawn(sc, 1), "default (joint, tracked)")[3].result
    b = measure(sc, redrawn(sc, 2), "default (joint, tracked)")[3].result
    inv = scenario_error(a, [list(r) for r in b])
    print(f"\nredrawing invariance (blobs, 3 keys): mean {inv.mean():.4f} %, max {inv.max():.4f} % of the diagonal")
    print()
    _end_to_end_report(1000, args.runs)


if __name__ == "__main__":
    main()
