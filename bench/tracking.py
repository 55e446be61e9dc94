"""Tracking benchmark: the cases of bench/cases.py under each method, worst frames and flips.

    python bench/tracking.py                         # every case, every method of bench/run.py
    python bench/tracking.py --split tune --kind font
    python bench/tracking.py --method default --options '{"multiscale": {"reparametrise": 0}}'
    python bench/tracking.py --stages '{"mine": {"stages": ["sample", "register", "fourier",
        "multiscale", "retarget"], "options": {"register": {"emphasis": 0}}}}' --method mine
    python bench/tracking.py --summary-only --json out.json

Per case, a markdown table of mean, 90th percentile and max error (% of the true target's
bounding-box diagonal), frames above twice the median, flips (fitted rotation more than 30 degrees
from the truth) and the worst frame with its rotation error; then a summary per kind and split.
Not part of the test suite.
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from cases import KINDS, Case, all_cases  # noqa: E402
from metrics import FLIP_DEGREES, fitted_rotation, markdown, sequence_metrics, summarize  # noqa: E402
from run import METHODS  # noqa: E402

from svgretarget.api import capture_retarget  # noqa: E402
from svgretarget.errors import ConfigError  # noqa: E402
from svgretarget.testing import scenario_error  # noqa: E402


def merge_options(base: dict | None, extra: dict | None) -> dict:
    """``extra`` merged over ``base`` (``{stage: {option: value}}``, nested dicts merged)."""
    out = copy.deepcopy(base or {})
    for k, v in (extra or {}).items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = merge_options(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def run_case(case: Case, spec: dict, options: dict | None = None, flip_degrees: float = FLIP_DEGREES,
             rotation: str = "first"):
    """Capture and retarget one case with one method.

    Parameters
    ----------
    spec : dict
        ``{"stages": (...), "options": {...}}`` as in bench/run.py's METHODS.
    options : dict, optional
        Merged over ``spec["options"]``.
    rotation : {"first", "blend"}
        How the fitted rotation is read (:func:`metrics.fitted_rotation`).

    Returns
    -------
    (SequenceMetrics, errors (F,), fitted rotation (F,), seconds)
    """
    opts = merge_options(spec.get("options"), options)
    t0 = time.perf_counter()
    job = capture_retarget(case.scenario.source_keys, case.frames, case.scenario.target_keys,
                           tuple(spec["stages"]), opts)
    dt = time.perf_counter() - t0
    err = scenario_error(job.result, case.scenario.truths)
    rot = fitted_rotation(job, rotation)
    return sequence_metrics(err, rot, case.rotation, flip_degrees), err, rot, dt


def _worker_init():
    try:
        from threadpoolctl import threadpool_limits

        threadpool_limits(1)
    except ImportError:  # pragma: no cover
        pass


def _case_runs(args):
    case, methods, options, flip, rotation = args
    return case.name, {m: run_case(case, spec, options, flip, rotation) for m, spec in methods.items()}


def evaluate(cases, methods: dict, options: dict | None = None, jobs: int = 1, flip_degrees: float = FLIP_DEGREES,
             rotation: str = "first"):
    """``{case name: {method: (SequenceMetrics, errors, fitted rotation, seconds)}}``, in case order."""
    work = [(c, methods, options, flip_degrees, rotation) for c in cases]
    if jobs > 1:
        with ProcessPoolExecutor(jobs, initializer=_worker_init) as ex:
            return dict(ex.map(_case_runs, work))
    return dict(map(_case_runs, work))


def resolve_methods(names, extra: dict | None = None) -> dict:
    """Methods by name: bench/run.py's METHODS plus ``extra``; a name may be a unique prefix or
    substring (``default``, ``paper``)."""
    pool = dict(METHODS)
    for name, spec in (extra or {}).items():
        if isinstance(spec, (list, tuple)):
            spec = {"stages": list(spec)}
        if "stages" not in spec:
            raise SystemExit(f"--stages: method {name!r} needs a 'stages' list")
        pool[name] = spec
    if not names:
        return pool
    out = {}
    for n in names:
        hits = [m for m in pool if m == n] or [m for m in pool if m.startswith(n)] or [m for m in pool if n in m]
        if len(hits) != 1:
            raise SystemExit(f"--method {n!r}: {'ambiguous' if hits else 'unknown'}; known: {', '.join(pool)}")
        out[hits[0]] = pool[hits[0]]
    return out


def _json_arg(text: str):
    if text.startswith("@"):
        with open(text[1:]) as fh:
            return json.load(fh)
    return json.loads(text)


def report(cases, results, methods, summary_only=False) -> str:
    out = []
    header = ["method", "mean %", "p90 %", "max %", ">2x median", "flips", "worst frame (rot err)"]
    if not summary_only:
        for c in cases:
            rows = [[m] + results[c.name][m][0].row() for m in methods]
            out.append(f"### {c.name} ({c.kind}, {c.split}): {c.note}\n\n{markdown(header, rows)}\n")
    groups = []
    for kind in KINDS:
        for split in ("tune", "report"):
            names = [c.name for c in cases if c.kind == kind and c.split == split]
            if names:
                groups.append((kind, split, names))
    rows = []
    for kind, split, names in groups:
        for m in methods:
            rows.append([f"{kind} / {split}", m] + summarize(results[n][m][0] for n in names).row())
    for m in methods:
        rows.append(["all", m] + summarize(results[c.name][m][0] for c in cases).row())
    out.append("### summary (means of per-case mean and p90; worst max; counts summed)\n\n"
               + markdown(["cases", "method", "n", "mean %", "p90 %", "max %", ">2x median", "flips"], rows))
    return "\n".join(out)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--split", choices=("tune", "report", "all"), default="all")
    ap.add_argument("--kind", action="append", choices=KINDS, help="repeatable (default: all kinds)")
    ap.add_argument("--case", action="append", help="keep cases whose name contains this (repeatable)")
    ap.add_argument("--method", action="append", help="method name, prefix or substring (repeatable; "
                                                      "default: all of bench/run.py's METHODS and --stages)")
    ap.add_argument("--options", type=_json_arg, default=None,
                    help="JSON (or @file) of stage options merged over each method's options")
    ap.add_argument("--stages", type=_json_arg, default=None,
                    help='JSON (or @file) of extra methods: {"name": {"stages": [...], "options": {...}}} '
                         'or {"name": [...stages]}')
    ap.add_argument("--frames", type=int, default=None, help="frames per case (default 50)")
    ap.add_argument("--flip-degrees", type=float, default=FLIP_DEGREES)
    ap.add_argument("--rotation", choices=("first", "blend"), default="first",
                    help="fitted rotation: the first key's similarity (default), or the weighted one the "
                         "retarget applies (differs only in the paper's per-key form)")
    ap.add_argument("--jobs", type=int, default=1, help="processes, one case at a time each")
    ap.add_argument("--summary-only", action="store_true")
    ap.add_argument("--json", help="write per-frame errors and rotations here")
    ap.add_argument("--no-download", action="store_true", help="leave font cases out unless cached")
    args = ap.parse_args(argv)

    methods = resolve_methods(args.method, args.stages)
    t0 = time.perf_counter()
    kw = {"frames": args.frames} if args.frames else {}
    cases = all_cases(args.kind, args.split, args.case, download=not args.no_download, **kw)
    if not cases:
        raise SystemExit("no case matches")
    t1 = time.perf_counter()
    try:
        results = evaluate(cases, methods, args.options, args.jobs, args.flip_degrees, args.rotation)
    except ConfigError as e:
        raise SystemExit(f"--options/--stages: {e}")
    t2 = time.perf_counter()
    if args.options:
        print(f"options merged over each method's: {json.dumps(args.options)}\n")
    print(report(cases, results, methods, args.summary_only))
    capture = sum(r[3] for per in results.values() for r in per.values())
    print(f"\n{len(cases)} cases x {len(methods)} methods; building the cases {t1 - t0:.1f} s, runs and "
          f"errors {t2 - t1:.1f} s (capture + retarget alone {capture:.1f} s); flips: rotation more than "
          f"{args.flip_degrees:g} deg from the truth (rotation read: {args.rotation})")
    if args.json:
        data = {c.name: {"kind": c.kind, "split": c.split, "note": c.note,
                         "true_rotation": c.rotation.tolist(),
                         "methods": {m: {"errors": r[1].tolist(), "rotation": r[2].tolist(), "seconds": r[3],
                                         "metrics": {k: v for k, v in vars(r[0]).items()}}
                                     for m, r in results[c.name].items()}}
                for c in cases}
        with open(args.json, "w") as fh:
            json.dump({"options": args.options, "methods": {m: methods[m] for m in methods}, "cases": data},
                      fh, indent=1, default=lambda o: list(o) if isinstance(o, tuple) else str(o))


if __name__ == "__main__":
    main()
