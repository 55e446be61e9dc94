"""The ``svgretarget`` command: a few lines over the library per command."""

from __future__ import annotations

import os
import sys
import time
from typing import List, Optional

import typer

from . import __version__
from .errors import SvgRetargetError

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="Capture the motion of a cartoon character drawn as SVG and replay it on another.")

_state = {"debug": False}


def _version(value: bool):
    if value:
        typer.echo(f"svgretarget {__version__}")
        raise typer.Exit()


@app.callback()
def main(
    debug: bool = typer.Option(False, "--debug", help="Show the full traceback on errors."),
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True, help="Print the version."),
):
    _state["debug"] = debug


def _fail(exc: BaseException) -> None:
    if _state["debug"]:
        raise exc
    lines = exc.problems if getattr(exc, "problems", None) and len(exc.problems) > 1 else [str(exc)]
    src = getattr(exc, "source", None)
    for line in lines:
        prefix = f"{src}: " if src and len(lines) > 1 else ""
        typer.echo(f"error: {prefix}{line}", err=True)
    raise typer.Exit(1)


class _Progress:
    """A one-line progress bar on stderr, shown only once a run has taken more than a second."""

    def __init__(self, quiet: bool):
        self.quiet = quiet
        self.start = time.perf_counter()
        self.shown = False

    def __call__(self, stage: str, done: int, total: int) -> None:
        if self.quiet or time.perf_counter() - self.start < 1.0:
            return
        width = 30
        fill = int(width * done / max(total, 1))
        sys.stderr.write(f"\r{stage:>8} [{'#' * fill}{'.' * (width - fill)}] {done}/{total}")
        sys.stderr.flush()
        self.shown = True

    def close(self) -> None:
        if self.shown:
            sys.stderr.write("\n")


FORCE = typer.Option(False, "--force", help="Overwrite files in the outputs that svgretarget did not write.")
SKIP = typer.Option(False, "--skip-bad-frames", help="Report and skip frames that cannot be used, instead of stopping.")
WORKERS = typer.Option(1, "--workers", "-j", min=1, help="Processes to spread the capture over (same bytes out).")


def _run(spec, quiet: bool, force: bool = False, skip: bool = False, workers: int = 1) -> None:
    import dataclasses

    from .pipeline import run

    spec = dataclasses.replace(spec, force=force, skip_bad_frames=skip, workers=workers)
    bar = _Progress(quiet)
    try:
        job = run(spec, progress=bar)
    finally:
        bar.close()
    for label, reason in job.skipped:
        typer.echo(f"warning: skipped frame {label!r}: {reason}", err=True)
    if not quiet:
        frames = sum(1 for p in job.written if os.path.basename(p).startswith("frame-"))
        extra = [p for p in job.written if not os.path.basename(p).startswith("frame-")]
        where = f" to {job.spec.output.frames}" if frames else ""
        skipped = f" ({len(job.skipped)} skipped)" if job.skipped else ""
        typer.echo(f"wrote {frames} frames{where}{skipped}" + "".join(f", {p}" for p in extra))


@app.command("run")
def run_cmd(
    job_file: str = typer.Argument(..., metavar="JOB.yaml", help="The job file."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="Print nothing but errors."),
    force: bool = FORCE,
    skip_bad_frames: bool = SKIP,
    workers: int = WORKERS,
):
    """Run a YAML job: capture the source motion and write the retargeted target."""
    from .config import load_job

    try:
        _run(load_job(job_file), quiet, force, skip_bad_frames, workers)
    except SvgRetargetError as exc:
        _fail(exc)


@app.command()
def retarget(
    source_keys: str = typer.Argument(..., help="SVG with the source key poses as layers."),
    target_keys: str = typer.Argument(..., help="SVG with the target in the same poses."),
    frames: str = typer.Argument(..., help="Source frames: layered SVG, folder or glob."),
    out: str = typer.Option(..., "--out", "-o", help="Folder for the frames."),
    animation: Optional[str] = typer.Option(None, "--animation", help="Also write one animated SVG."),
    fps: float = typer.Option(12.0, "--fps", help="Frames per second of the animation."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="Print nothing but errors."),
    force: bool = FORCE,
    skip_bad_frames: bool = SKIP,
    workers: int = WORKERS,
):
    """Retarget with the default pipeline, without a job file."""
    from .config import parse_job

    data = {"source": {"keys": source_keys, "frames": frames}, "target": {"keys": target_keys},
            "output": {"frames": out, "animation": animation, "fps": fps}}
    try:
        _run(parse_job(data, os.getcwd(), "command line"), quiet, force, skip_bad_frames, workers)
    except SvgRetargetError as exc:
        _fail(exc)


@app.command()
def capture(
    inputs: List[str] = typer.Argument(..., metavar="JOB.yaml | SOURCE_KEYS FRAMES",
                                       help="A job file, or the source keys and frames."),
    out: str = typer.Option(..., "--out", "-o", help="The motion file (JSON) to write."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="Print nothing but errors."),
    force: bool = FORCE,
    skip_bad_frames: bool = SKIP,
    workers: int = WORKERS,
):
    """Capture the source motion into a JSON file, to apply to any target later."""
    import dataclasses

    from .config import load_job, parse_job
    from .io import manifest, motion
    from .pipeline import run_from, split_capture, Job

    try:
        if len(inputs) == 1 and inputs[0].lower().endswith((".yaml", ".yml")):
            spec = load_job(inputs[0])
        elif len(inputs) == 2:
            spec = parse_job({"source": {"keys": inputs[0], "frames": inputs[1]},
                              "target": {"keys": inputs[0]}, "output": {"motion": out}},
                             os.getcwd(), "command line")
        else:
            raise typer.BadParameter("give a job file, or the source keys and the frames")
        before, _ = split_capture(spec)
        path = os.path.abspath(out)
        spec = dataclasses.replace(spec, pipeline=before, force=force, skip_bad_frames=skip_bad_frames,
                                   workers=workers)
        manifest.check([path], force)
        bar = _Progress(quiet)
        try:
            job = run_from(Job(spec=spec, progress=bar))
        finally:
            bar.close()
        from svgretarget.stages.io import motion_of

        text = motion.to_json(motion_of(job))
        from .io.svgout import atomic_write

        atomic_write(path, text)
        manifest.record(os.path.dirname(path), {os.path.basename(path): text.encode()})
        for label, reason in job.skipped:
            typer.echo(f"warning: skipped frame {label!r}: {reason}", err=True)
        if not quiet:
            typer.echo(f"captured {job.fit.weights.shape[0]} frames to {out}")
    except SvgRetargetError as exc:
        _fail(exc)


@app.command()
def apply(
    motion_file: str = typer.Argument(..., metavar="MOTION.json", help="A motion saved by capture."),
    target_keys: str = typer.Argument(..., help="SVG with the target in the source's key poses."),
    out: Optional[str] = typer.Option(None, "--out", "-o", help="Folder for the frames."),
    animation: Optional[str] = typer.Option(None, "--animation", help="Also write one animated SVG."),
    layered: Optional[str] = typer.Option(None, "--layered", help="Also write one Inkscape file, a layer per frame."),
    fps: float = typer.Option(12.0, "--fps", help="Frames per second of the animation."),
    precision: int = typer.Option(3, "--precision", help="Decimal places of coordinates."),
    polyline: bool = typer.Option(False, "--polyline", help="Write polygons instead of Béziers."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="Print nothing but errors."),
    force: bool = FORCE,
):
    """Retarget a saved motion onto a target, without capturing again."""
    from .config import parse_job
    from .io import motion
    from .pipeline import Job, run_from

    try:
        mo = motion.load(motion_file)
        data = {"source": {"keys": "-", "frames": "-"}, "target": {"keys": target_keys},
                "output": {"frames": out, "animation": animation, "layered": layered, "fps": fps},
                "pipeline": ["load", {"use": "sample", "with": {"samples": mo.samples}}, "register",
                             "retarget", {"use": "write", "with": {"precision": precision,
                                                                   "curves": "polyline" if polyline else "bezier"}}]}
        import dataclasses

        from .pipeline import StageRegistry

        spec = parse_job(data, os.getcwd(), "command line", check=False)
        spec = dataclasses.replace(spec, source=None, force=force)
        bar = _Progress(quiet)
        job = Job(spec=spec, fit=mo.fit, page=mo.page, frame_numbers=mo.frame_numbers,
                  frame_labels=mo.frame_labels, capture_digest=mo.digest, progress=bar)
        try:
            job = run_from(_keys_like(job, mo, motion_file, StageRegistry.installed()))
        finally:
            bar.close()
        if not quiet:
            n = sum(1 for p in job.written if os.path.basename(p).startswith("frame-"))
            typer.echo(f"wrote {n} frames" + "".join(f", {p}" for p in job.written
                                                    if not os.path.basename(p).startswith("frame-")))
    except SvgRetargetError as exc:
        _fail(exc)


def _keys_like(job, mo, motion_file, registry):
    """Load the target first, so its keys can be checked against (and ordered like) the motion's."""
    import dataclasses

    from .errors import InputError
    from .io.svgread import Document

    load = registry.get("load")(job.spec.pipeline[0].config)
    job = load(job)
    layers = job.target_keys.layers
    if len(layers) != len(mo.keys):
        raise InputError(f"key count mismatch: {motion_file} was captured with {len(mo.keys)} key poses, "
                         f"{job.spec.target.keys} has {len(layers)}")
    labels = [d.label for d in layers]
    if set(labels) == set(mo.keys) and len(set(labels)) == len(labels) and labels != list(mo.keys):
        by = {d.label: d for d in layers}
        job = dataclasses.replace(job, target_keys=Document(job.target_keys.path, job.target_keys.page,
                                                             tuple(by[k] for k in mo.keys)))
    rest = dataclasses.replace(job.spec, pipeline=job.spec.pipeline[1:])
    return dataclasses.replace(job, spec=rest)


@app.command()
def preview(
    job_file: str = typer.Argument(..., metavar="JOB.yaml"),
    out: str = typer.Option(..., "--out", "-o", help="The HTML file to write."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="Print nothing but errors."),
    force: bool = FORCE,
):
    """Write one self-contained HTML page: source and retargeted animation side by side."""
    import dataclasses

    from .config import load_job
    from .io import manifest
    from .io.preview import drawing_parts, preview_html
    from .io.svgout import atomic_write
    from .pipeline import Job, StageRegistry, run_from

    try:
        spec = load_job(job_file)
        reg = StageRegistry.installed()
        writers = [s for s in spec.pipeline if "written" in reg.get(s.use).provides]
        steps = tuple(s for s in spec.pipeline if s not in writers)
        path = os.path.abspath(out)
        manifest.check([path], force)
        bar = _Progress(quiet)
        try:
            job = run_from(Job(spec=dataclasses.replace(spec, pipeline=steps), progress=bar), reg)
        finally:
            bar.close()
        from svgretarget.stages.io import output_frames

        wcfg = writers[0].config if writers else reg.get("write").Config()
        outs = output_frames(job, wcfg)
        kept = [job.frames[n - 1] for n in job.frame_numbers]
        text = preview_html(job.page, [drawing_parts(d) for d in kept], outs,
                            [drawing_parts(d) for d in job.source_keys.layers],
                            [drawing_parts(d) for d in job.target_keys.layers],
                            list(job.frame_labels), job.fit.error, spec.output.fps,
                            f"svgretarget preview: {os.path.basename(job_file)}")
        atomic_write(path, text)
        manifest.record(os.path.dirname(path), {os.path.basename(path): text.encode()})
        if not quiet:
            typer.echo(f"wrote {out} ({len(outs)} frames)")
    except SvgRetargetError as exc:
        _fail(exc)


@app.command()
def validate(job_file: str = typer.Argument(..., metavar="JOB.yaml")):
    """Check a job file without running it."""
    from .config import load_job

    try:
        spec = load_job(job_file)
    except SvgRetargetError as exc:
        _fail(exc)
    typer.echo(f"{job_file}: ok ({len(spec.pipeline)} stages: {', '.join(s.use for s in spec.pipeline)})")


@app.command()
def stages(markdown: bool = typer.Option(False, "--markdown", help="Print the job reference "
                                         "(docs/config.md) for the built-in stages instead.")):
    """List the installed stages, their options with defaults, and the package of each."""
    from .config import describe, reference_markdown
    from .pipeline import StageRegistry

    reg = StageRegistry.installed()
    if markdown:
        typer.echo(reference_markdown(reg), nl=False)
        return
    for name in reg.names():
        try:
            cls = reg.get(name)
        except SvgRetargetError as exc:
            typer.echo(f"{name}  (broken: {exc})")
            continue
        doc = (cls.__doc__ or "").strip().splitlines()
        typer.echo(f"{name}  [{reg.origin(name)}]  {doc[0] if doc else ''}")
        for opt, tp, default, help_ in describe(cls.Config):
            typer.echo(f"    {opt}: {tp} = {default!r}  {help_}")


def entry() -> None:
    """Console entry point: usage errors exit 2, job and input errors 1."""
    app()


if __name__ == "__main__":  # pragma: no cover
    entry()
