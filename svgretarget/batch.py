"""Many jobs at once on Dask distributed: the ``batch`` command as functions.

A batch is a list of :class:`BatchJob`: job files (each run exactly as ``svgretarget run`` runs
it) and motion x target pairs (each applied exactly as ``svgretarget apply`` applies it). The
client validates every job first; then each job is one Dask task, run on a worker process with
``workers=1`` inside (a worker is already one of many processes). A task never raises: a job's
failure comes back as its result, so one broken job never stops the others. A worker lost
mid-job is the scheduler's to handle: it runs the task again elsewhere (on the local cluster,
once; on a cluster of yours, as often as its ``distributed.scheduler.allowed-failures`` says),
then reports the job as failed.

Dask is imported only inside :func:`run_batch`, so the rest of this module (collecting and
validating jobs, running one job) works without it.
"""

from __future__ import annotations

import dataclasses
import glob as globmod
import json
import os
import socket
import sys
import time
import uuid
from dataclasses import dataclass

from .errors import ConfigError, InputError, SvgRetargetError

INSTALL_HINT = "svgretarget batch needs Dask distributed: pip install 'svgretarget[dask]'"


@dataclass(frozen=True)
class BatchJob:
    """One job of a batch: a job file, or a saved motion applied to a target into ``out``."""

    name: str  # what the messages and the report call it: the job file, or "MOTION -> TARGET"
    job_file: str | None = None
    motion: str | None = None
    target: str | None = None
    out: str | None = None  # the folder for an applied motion's frames (OUT/<motion>/<target>)
    animation: bool = False  # also write OUT/<motion>/<target>/animation.svg
    fps: float = 12.0


@dataclass
class Result:
    """What became of one job: ``status`` is ``done``, ``skipped`` (``--resume``: its outputs
    were complete and unchanged) or ``failed`` with a one-line ``error``."""

    job: str
    status: str
    seconds: float = 0.0
    frames: int = 0
    error: str | None = None
    worker: str | None = None
    pid: int | None = None


# --- collecting the jobs ---------------------------------------------------------------------

def _is_glob(p: str) -> bool:
    return any(ch in p for ch in "*?[")


def _expand(pattern: str, what: str, problems: list[str]) -> list[str]:
    if not _is_glob(pattern):
        return [pattern]
    found = sorted(f for f in globmod.glob(pattern) if os.path.isfile(f))
    if not found:
        problems.append(f"{pattern}: no {what} match this pattern")
    return found


def _read_yaml(path: str):
    import yaml

    try:
        with open(path, encoding="utf-8") as fh:
            return yaml.safe_load(fh)
    except (OSError, UnicodeDecodeError, yaml.YAMLError):
        return None  # load_job says what is wrong with it, as for any job


def _batch_file_entries(path: str, data, problems: list[str]) -> list[str] | None:
    """The job files a batch file lists (``[a.yaml, ...]`` or ``{jobs: [...]}``; relative to
    the batch file, globs allowed); ``None`` when ``data`` is not a batch file."""
    if isinstance(data, dict) and "jobs" in data:
        extra = sorted(set(data) - {"jobs"})
        if extra:
            problems.append(f"{path}: {extra[0]}: unknown key; a batch file has only 'jobs'")
        items = data["jobs"]
    elif isinstance(data, list):
        items = data
    else:
        return None
    if not isinstance(items, list) or not all(isinstance(i, str) for i in items):
        problems.append(f"{path}: jobs: expected a list of job files (paths or globs), got {items!r}")
        return []
    base = os.path.dirname(path)
    out = []
    for item in items:
        p = os.path.expanduser(item)
        out += _expand(p if os.path.isabs(p) else os.path.join(base, p), "job files", problems)
    return out


def collect(args: list[str], motions: str | None = None, targets: str | None = None, out: str | None = None,
            animation: bool = False, fps: float = 12.0) -> list[BatchJob]:
    """The jobs of a command line: job files, globs of them and batch files in ``args``; and every
    motion of the glob ``motions`` applied to every target of ``targets`` into ``out``.

    Raises
    ------
    ConfigError
        Naming each argument that gives no job, and each pair of jobs writing to one place.
    """
    problems: list[str] = []
    files: list[str] = []
    for arg in args:
        for path in _expand(arg, "job files", problems):
            listed = _batch_file_entries(path, _read_yaml(path), problems) \
                if path.lower().endswith((".yaml", ".yml")) else None
            files += [path] if listed is None else listed
    jobs = [BatchJob(f, job_file=f) for f in files]
    if (motions is None) != (targets is None) or (motions is not None and not out):
        problems.append("--motions, --targets and --out go together")
    elif motions is not None:
        ms = _expand(motions, "motion files", problems)
        ts = _expand(targets, "target files", problems)
        m_names, t_names = folder_names(ms), folder_names(ts)
        for m in ms:
            for t in ts:
                folder = os.path.join(out, m_names[m], t_names[t])
                jobs.append(BatchJob(f"{m} -> {t}", motion=m, target=t, out=folder, animation=animation, fps=fps))
    if not jobs and not problems:
        problems.append("no jobs: give job files, globs or batch files, or --motions and --targets")
    if problems:
        raise ConfigError(problems)
    return jobs


def _stem(path: str) -> str:
    name = os.path.basename(path)
    for suffix in (".svgz", ".svg", ".json"):
        if name.lower().endswith(suffix):
            return name[: -len(suffix)]
    return os.path.splitext(name)[0]


def folder_names(paths: list[str]) -> dict[str, str]:
    """A distinct output folder name for each file: its stem (``ghost`` for ``cast/ghost.svg``);
    where stems repeat (``hop/motion.json``, ``walker/motion.json``), the stem after as many of
    its parent folders as tell the files apart (``hop-motion``, ``walker-motion``); where even
    that repeats, a numbered suffix."""
    def tail(path: str, depth: int) -> str:
        parts = os.path.normpath(os.path.abspath(path)).split(os.sep)[:-1]
        parents = [p for p in parts if p][-depth:] if depth else []
        return "-".join(parents + [_stem(path)])

    names: dict[str, str] = {}
    groups: dict[str, list[str]] = {}
    for p in dict.fromkeys(paths):
        groups.setdefault(_stem(p), []).append(p)
    for stem, group in groups.items():
        depth = 0
        max_depth = max(len(os.path.normpath(os.path.abspath(p)).split(os.sep)) for p in group)
        while len({tail(p, depth) for p in group}) < len(group) and depth < max_depth:
            depth += 1
        for p in group:
            names[p] = tail(p, depth)
    taken: dict[str, int] = {}
    for p, name in names.items():  # names made of folders may still meet another file's stem
        n = taken.get(name, 0)
        taken[name] = n + 1
        if n:
            while f"{name}-{n + 1}" in taken:
                n += 1
            names[p] = f"{name}-{n + 1}"
            taken[names[p]] = 1
    return names


# --- validating and running one job (on the client, and on a worker) --------------------------

def spec_of(job: BatchJob, force: bool = False):
    """The pipeline :class:`~svgretarget.pipeline.Job` a batch job runs, not yet run: for a job
    file, as ``svgretarget run`` builds it (``load_job``, then ``force`` and one process); for a
    motion and a target, as ``svgretarget apply -o OUT/<motion>/<target>`` does.

    Raises
    ------
    SvgRetargetError
        A config error of the job file, or a motion file that cannot be read.
    """
    from .pipeline import Job

    if job.job_file is not None:
        from .config import load_job

        spec = dataclasses.replace(load_job(job.job_file), force=force, workers=1)
        return Job(spec=spec)
    from .api import apply_job
    from .config import OutputSpec

    anim = os.path.join(job.out, "animation.svg") if job.animation else None
    return apply_job(job.motion, job.target, OutputSpec(job.out, anim, None, None, job.fps), {}, force,
                     None, os.getcwd())


def validate(jobs: list[BatchJob], force: bool = False) -> list:
    """Check every job before any runs and return their pipeline jobs (see :func:`spec_of`); a
    :class:`ConfigError` lists every bad job's problems (each line starts with the job: its
    config, inputs missing or unreadable, output places unfit for their kind), and each place two
    jobs would both write (any kind of output, :data:`svgretarget.output_kinds.KINDS`)."""
    from .config import input_problems
    from .output_kinds import place_problems, places

    problems: list[str] = []
    owners: dict[str, tuple] = {}
    pjobs = []
    for job in jobs:
        try:
            pjob = spec_of(job, force)
        except SvgRetargetError as exc:
            lines = getattr(exc, "problems", None) or [str(exc)]
            problems += [f"{job.name}: {line}" for line in lines]
            continue
        out = pjob.spec.output
        problems += [f"{job.name}: {line}" for line in input_problems(pjob.spec) + place_problems(out)]
        for place in dict.fromkeys(p for _, p in places(out)):
            other = owners.setdefault(os.path.abspath(place), (len(pjobs), job.name))
            if other[0] != len(pjobs):
                problems.append(f"{job.name}: writes {place}, as {other[1]} does")
        pjobs.append(pjob)
    if problems:
        raise ConfigError(problems)
    return pjobs


def outputs_complete(pjob) -> bool:
    """Whether a job's outputs are all there (every kind of output it asks for,
    :func:`svgretarget.output_kinds.planned_paths`), each listed in its folder's manifest with
    the bytes svgretarget wrote, and by a run of this job on these inputs (the job digest the
    manifest recorded with it is the one the job would write now)."""
    from .io import manifest
    from .output_kinds import planned_paths
    from .outputs import output_digest_of

    try:
        paths = planned_paths(pjob)
    except SvgRetargetError:
        return False
    if not paths or not all(os.path.isfile(p) for p in paths):
        return False
    digest = output_digest_of(pjob)
    listed: dict[str, tuple] = {}
    for p in paths:
        folder, name = os.path.split(os.path.abspath(p))
        files, made = listed.setdefault(folder, (manifest.read(folder), manifest.jobs(folder)))
        if name not in files or made.get(name) != digest:
            return False
        with open(p, "rb") as fh:  # changed since it was written
            if manifest.digest(fh.read()) != files[name]:
                return False
    return True


def _inputs(pjob) -> list[str]:
    spec = pjob.spec
    paths = [spec.target.keys] + ([pjob.motion_file] if pjob.motion_file else [])
    if spec.source is not None:
        keys = [spec.source.keys] if isinstance(spec.source.keys, str) else []  # not {frames: [...]}
        paths += keys + ([] if _is_glob(spec.source.frames) else [spec.source.frames])
    return [os.path.abspath(p) for p in paths]


def _output_tops(pjob) -> list[str]:
    """For each output place of a job, its nearest folder that exists (where it will be made)."""
    from .output_kinds import places

    tops = []
    for kind, place in places(pjob.spec.output):
        top = os.path.abspath(place if kind.folder else os.path.dirname(place))
        while not os.path.exists(top) and os.path.dirname(top) != top:
            top = os.path.dirname(top)
        tops.append(top)
    return tops


@dataclass(frozen=True)
class Reach:
    """What a worker must see of a job that the client sees: its job file, its inputs, and a
    probe file the client left in each output's nearest existing folder (a folder of the same
    name on another disk would take the outputs where nobody looks for them)."""

    job: str
    files: tuple  # job file and inputs, as the client sees them
    probes: tuple  # (output folder, probe file in it)


def reach_of(job: BatchJob, pjob, probe_name: str) -> Reach:
    """The :class:`Reach` of a job as this (the client's) machine sees it; makes the probes."""
    files = ([os.path.abspath(job.job_file)] if job.job_file else []) + _inputs(pjob)
    probes = []
    for top in dict.fromkeys(_output_tops(pjob)):
        probe = os.path.join(top, probe_name)
        try:
            if not os.path.exists(probe):
                with open(probe, "w"):
                    pass
        except OSError:
            continue  # not writable here either: the job fails on its own, naming it
        probes.append((top, probe))
    return Reach(job.name, tuple(p for p in files if os.path.exists(p)), tuple(probes))


def preflight(reaches: list[Reach]) -> list[str]:
    """Run on each worker: ``JOB: PATH ...`` for each path of a job that the client reaches and
    this machine does not."""
    host = socket.gethostname()
    lines = []
    for r in reaches:
        lines += [f"{r.job}: {p} is not reachable from the worker on {host}" for p in r.files
                  if not os.path.exists(p)]
        for top, probe in r.probes:
            if not os.path.exists(probe):
                lines.append(f"{r.job}: output folder {top} is not the client's folder on the worker on {host} "
                             f"(outputs must be reachable from the workers)")
            elif not os.access(top, os.W_OK | os.X_OK):
                lines.append(f"{r.job}: output folder {top} is not writable on the worker on {host}")
    return lines


def run_one(job: BatchJob, force: bool = False, resume: bool = False) -> Result:
    """Run one job in this process, the way ``run`` (or ``apply``) does, single-process; never
    raises: a failure is a ``failed`` result with the one-line error."""
    from threadpoolctl import threadpool_limits

    from .config import check_job
    from .pipeline import run_from

    t0 = time.perf_counter()
    where = {"pid": os.getpid()}
    try:
        from distributed import get_worker

        where["worker"] = get_worker().address
    except (ImportError, ValueError):
        pass
    try:
        pjob = spec_of(job, force)
        if resume and outputs_complete(pjob):
            return Result(job.name, "skipped", time.perf_counter() - t0, **where)
        check_job(pjob, force)  # before the work: what it would overwrite
        # one of several processes: a multi-threaded BLAS in each would fight over the cores
        with threadpool_limits(1):
            done = run_from(pjob)
        frames = sum(1 for p in done.written if os.path.basename(p).startswith("frame-"))
        return Result(job.name, "done", time.perf_counter() - t0, frames, **where)
    except SvgRetargetError as exc:
        error = " ".join(str(exc).split())
    except Exception as exc:  # a bug, not a job's fault: still only this job fails
        error = " ".join(f"{type(exc).__name__}: {exc}".split())
    return Result(job.name, "failed", time.perf_counter() - t0, error=error, **where)


# --- the batch on a cluster ------------------------------------------------------------------

class Progress:
    """``batch [#####.....] 12/40 done, 1 failed`` on stderr, on a terminal and unless quiet."""

    def __init__(self, total: int, quiet: bool = False, stream=None):
        self.total = total
        self.stream = stream or sys.stderr
        self.show = not quiet and self.stream.isatty()
        self.done = self.failed = 0

    def __call__(self, result: Result) -> None:
        self.done += 1
        self.failed += result.status == "failed"
        if self.show:
            fill = int(30 * self.done / max(self.total, 1))
            fails = f", {self.failed} failed" if self.failed else ""
            self.stream.write(f"\r     batch [{'#' * fill}{'.' * (30 - fill)}] {self.done}/{self.total} done{fails}\033[K")
            self.stream.flush()

    def close(self) -> None:
        if self.show and self.done:
            self.stream.write("\n")


def run_batch(jobs: list[BatchJob], scheduler: str | None = None, workers: int = 0, force: bool = False,
              resume: bool = False, on_result=None, timeout: float = 60.0) -> list[Result]:
    """Validate every job, then run them all on Dask and return their results in job order.

    Parameters
    ----------
    scheduler : str, optional
        ``tcp://HOST:PORT`` of a running scheduler; default: a local cluster of ``workers``
        processes (0: one per core), one thread each.
    on_result : callable, optional
        Called with each :class:`Result` as it comes in (a progress bar).
    timeout : float
        Seconds to wait for a first worker of a running scheduler.

    Raises
    ------
    ConfigError
        Before anything runs: every bad job, or every path a worker cannot reach.
    ImportError
        Without Dask distributed (:data:`INSTALL_HINT` says how to get it).
    """
    import dask
    from distributed import Client, LocalCluster, as_completed

    pjobs = validate(jobs, force)
    probe_name = f".svgretarget-probe-{uuid.uuid4().hex[:12]}"
    reaches = [reach_of(job, pjob, probe_name) for job, pjob in zip(jobs, pjobs)]
    cluster = client = None
    try:
        if scheduler is None:
            n = workers or (len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1)
            # a job lost with its worker runs once more, then counts as failed
            with dask.config.set({"distributed.scheduler.allowed-failures": 1}):
                cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                                       host="127.0.0.1", silence_logs=40)
            client = Client(cluster)
        else:
            try:
                client = Client(scheduler, timeout=timeout)
            except (OSError, ValueError) as exc:
                raise SvgRetargetError(f"--scheduler {scheduler}: cannot connect: {exc}") from None
        try:
            client.wait_for_workers(1, timeout=timeout)
        except (TimeoutError, OSError):
            raise SvgRetargetError(f"no worker joined the scheduler within {timeout:g} s") from None
        # outputs must be reachable from the workers: say which are not before anything runs
        seen = client.run(preflight, reaches)
        problems = sorted({line for lines in seen.values() for line in lines})
        if problems:
            raise ConfigError(problems)
        for r in reaches:
            for _, probe in r.probes:
                _unlink(probe)
        futures = {client.submit(run_one, job, force, resume, key=f"svgretarget-batch-{probe_name[-12:]}-{i}",
                                 pure=False): i for i, job in enumerate(jobs)}
        results: list[Result | None] = [None] * len(jobs)
        for fut in as_completed(futures):
            i = futures[fut]
            try:
                res = fut.result()
            except Exception as exc:  # the task's worker died (more often than allowed)
                res = Result(jobs[i].name, "failed",
                             error=" ".join(f"lost its worker: {type(exc).__name__}: {exc}".split()))
            results[i] = res
            if on_result is not None:
                on_result(res)
        return results  # type: ignore[return-value]
    finally:
        for r in reaches:
            for _, probe in r.probes:
                _unlink(probe)
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()


def _unlink(path: str) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass


def write_report(path: str, results: list[Result], force: bool = False) -> None:
    """``report.json``: per job its status, seconds, frames written and error."""
    from .io import manifest

    rows = [{"job": r.job, "status": r.status, "seconds": round(r.seconds, 3), "frames": r.frames,
             "error": r.error} for r in results]
    counts = {s: sum(r.status == s for r in results) for s in ("done", "skipped", "failed")}
    try:
        manifest.write_file(path, json.dumps({"jobs": rows, **counts}, indent=1) + "\n", force)
    except InputError as exc:
        raise SvgRetargetError(f"--report {exc}") from None
