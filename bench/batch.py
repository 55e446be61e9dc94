"""Benchmark of ``svgretarget batch``: N jobs (copies of examples/hop with F frames each) on a
local Dask cluster of 1 and 2 worker processes, against running them one after another.

    python bench/batch.py                 # 40 jobs of 250 frames
    python bench/batch.py --jobs 10 --frames 60

Baselines: ``svgretarget run -q -j 1 JOB`` one after another (a shell loop: each pays Python's
start and imports), and ``pipeline.run`` in one warm process (the jobs' own work). The cluster is
started once before the timed batches (its start is reported apart); the per-job overhead is a
1-worker batch's seconds per job minus the warm in-process seconds per job. Time per job as jobs
are added: 1-worker batches of N/4, N/2 and N jobs.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import os
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)


def make_jobs(where: str, count: int, frames: int) -> list[str]:
    from svgretarget.testing import bezier_path_data, layered_svg

    spec = importlib.util.spec_from_file_location("hop_example", os.path.join(ROOT, "examples", "hop", "make_example.py"))
    hop = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(hop)
    text = layered_svg([(f"frame {i + 1:03d}", [("body", bezier_path_data(z))]) for i, z in enumerate(hop.frames(frames))])
    files = []
    for i in range(count):
        dst = os.path.join(where, f"job{i:03d}")
        shutil.copytree(os.path.join(ROOT, "examples", "hop"), dst, ignore=shutil.ignore_patterns("out", "*.py"))
        with open(os.path.join(dst, "source_frames.svg"), "w") as fh:
            fh.write(text)
        files.append(os.path.join(dst, "job.yaml"))
    return files


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=40)
    ap.add_argument("--frames", type=int, default=250)
    args = ap.parse_args()

    from distributed import Client, LocalCluster

    from svgretarget import batch as b
    from svgretarget.pipeline import run

    with tempfile.TemporaryDirectory(prefix="svgretarget-bench-batch-") as tmp:
        files = make_jobs(tmp, args.jobs, args.frames)
        n = len(files)
        print(f"{n} jobs of {args.frames} frames; {os.cpu_count()} cores; load average "
              f"{os.getloadavg()[0]:.2f} at the start")

        t0 = time.perf_counter()
        for f in files:
            subprocess.run([sys.executable, "-m", "svgretarget", "run", "-q", "-j", "1", "--force", f],
                           check=True, cwd=ROOT)
        shell = time.perf_counter() - t0
        print(f"`svgretarget run -j 1` one after another: {shell:7.2f} s  ({shell / n:.3f} s/job)")

        jobs = b.collect(files)
        pjobs = b.validate(jobs, force=True)
        run(pjobs[0].spec)  # warm: imports, caches
        t0 = time.perf_counter()
        for pj in pjobs:
            run(dataclasses.replace(pj.spec, workers=1))
        warm = time.perf_counter() - t0
        print(f"pipeline.run in one warm process:         {warm:7.2f} s  ({warm / n:.3f} s/job)")

        for workers in (1, 2):
            t0 = time.perf_counter()
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                                   host="127.0.0.1", silence_logs=40)
            client = Client(cluster)
            client.wait_for_workers(workers)
            start = time.perf_counter() - t0
            try:
                b.run_batch(jobs[:1], cluster.scheduler_address, force=True)  # warm the workers' imports
                sizes = sorted({max(1, n // 4), max(1, n // 2), n}) if workers == 1 else [n]
                for size in sizes:
                    t0 = time.perf_counter()
                    results = b.run_batch(jobs[:size], cluster.scheduler_address, force=True)
                    wall = time.perf_counter() - t0
                    assert all(r.status == "done" for r in results), [r.error for r in results if r.error]
                    inside = sum(r.seconds for r in results)
                    line = (f"batch, {workers} worker{'s' if workers > 1 else ' '}, {size:3d} jobs:       {wall:7.2f} s  "
                            f"({wall / size:.3f} s/job; in the tasks {inside / size:.3f} s/job)")
                    if size == n:
                        line += f"  speed-up {shell / wall:.2f}x over the shell loop, {warm / wall:.2f}x over warm"
                    if workers == 1:
                        line += f"; overhead {wall / size - warm / n:+.3f} s/job"
                    print(line)
            finally:
                client.close()
                cluster.close()
            print(f"  (local cluster of {workers} started in {start:.2f} s, not counted above)")
        print(f"load average {os.getloadavg()[0]:.2f} at the end (the machine is shared)")


if __name__ == "__main__":
    main()
