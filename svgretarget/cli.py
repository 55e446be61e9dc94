"""The ``svgretarget`` command: a few lines over the library per command."""

from __future__ import annotations

import os
import sys
import time
from typing import List, Optional

import typer

from . import __version__
from .commandline import Command, Group
from .errors import SvgRetargetError

app = typer.Typer(cls=Group, add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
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
    """A one-line progress bar on stderr, shown only on a terminal and once a run has taken more
    than a second."""

    def __init__(self, quiet: bool):
        self.quiet = quiet or not sys.stderr.isatty()
        self.start = time.perf_counter()
        self.shown = False

    def __call__(self, stage: str, done: int, total: int) -> None:
        if self.quiet or time.perf_counter() - self.start < 1.0:
            return
        width = 30
        fill = int(width * done / max(total, 1))
        # \033[K clears what a longer line before left on the terminal
        sys.stderr.write(f"\r{stage:>10} [{'#' * fill}{'.' * (width - fill)}] {done}/{total}\033[K")
        sys.stderr.flush()
        self.shown = True

    def close(self) -> None:
        if self.shown:
            sys.stderr.write("\n")


FORCE = typer.Option(False, "--force", help="Overwrite files in the outputs that svgretarget did not write.")
SKIP = typer.Option(False, "--skip-bad-frames", help="Report and skip frames that cannot be used, instead of stopping.")
LOTTIE = typer.Option(None, "--lottie", help="Also write one Lottie animation (JSON), a shape layer per part.")
#: Every kind of frames input (svgretarget.io.frames, .raster): the commands that read frames say so.
FRAMES_HELP = "Source frames: a layered SVG, a folder or glob of SVGs or images, a GIF, a video or Lottie JSON."
WORKERS = typer.Option(0, "--workers", "-j", min=0, help="Processes to spread the frames over; 0: one per core "
                       "(same bytes out with any number).")


def _run(spec, quiet: bool, force: bool = False, skip: bool = False, workers: int = 0,
         source: str | None = None) -> None:
    import dataclasses

    from .config import check_job
    from .pipeline import run

    spec = dataclasses.replace(spec, force=force, skip_bad_frames=skip, workers=workers)
    check_job(spec, force, source)
    bar = _Progress(quiet)
    try:
        job = run(spec, progress=bar)
    finally:
        bar.close()
    _report(job, quiet)


def _check_lines(job) -> list[str]:
    """One line per run of frames an artist should look at (silent when there are none)."""
    from .core.track import frames_to_check

    fit = getattr(job, "fit", None)
    if fit is None or getattr(fit, "margin", None) is None or not fit.margin.size:
        return []
    numbers = list(job.frame_numbers) or list(range(1, fit.margin.size + 1))
    out = []
    for a, b, reason in frames_to_check(fit.margin, fit.error):
        first, last = numbers[a - 1], numbers[b - 1]
        span = f"frame {first}" if first == last else f"frames {first}-{last}"
        out.append(f"check {span}: {reason}")
    return out


def _report(job, quiet: bool, summary: str | None = None) -> None:
    """Warn about skipped frames; say what was written (or ``summary``)."""
    for label, reason in job.skipped:
        typer.echo(f"warning: skipped frame {label!r}: {reason}", err=True)
    pairing = _pairing_warning(job)
    if pairing:
        typer.echo(pairing, err=True)
    if quiet:
        return
    from .io.leftout import job_lines

    for text in job_lines(job):
        typer.echo(text, err=True)
    for text in _check_lines(job):
        typer.echo(text, err=True)
    skipped = f" ({len(job.skipped)} skipped)" if job.skipped else ""
    if summary is None:
        def is_frame(p, ext=".svg"):
            return os.path.basename(p).startswith("frame-") and p.endswith(ext)

        frames = sum(1 for p in job.written if is_frame(p))
        pngs = sum(1 for p in job.written if is_frame(p, ".png"))
        # only what was written: a job without output.frames writes no frame files
        said = ([f"{frames} frames to {job.spec.output.frames}"] if frames else []) \
            + ([f"{pngs} PNG frames to {job.spec.output.png}"] if pngs else []) \
            + [p for p in job.written if not (is_frame(p) or is_frame(p, ".png"))]
        summary = "wrote " + ", ".join(said) if said else "wrote nothing"
    typer.echo(summary + skipped)


def _pairing_warning(job) -> str:
    """A line when the key poses were paired by order and their labels do not match."""
    from .io.labels import paired_by_order_line

    tgt = job.target_keys
    if tgt is None:
        return ""
    if job.source_keys is not None:
        src, where = [d.label for d in job.source_keys.layers], job.source_keys.path
    else:  # a saved motion's keys
        src, where = list(job.key_labels), job.motion_file
    return paired_by_order_line(src, where, [d.label for d in tgt.layers], tgt.path)


@app.command("run", cls=Command)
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
        _run(load_job(job_file), quiet, force, skip_bad_frames, workers, job_file)
    except SvgRetargetError as exc:
        _fail(exc)


@app.command(cls=Command)
def retarget(
    source_keys: str = typer.Argument(..., metavar="SOURCE_KEYS", help="SVG with the source key poses as layers."),
    target_keys: str = typer.Argument(..., metavar="TARGET_KEYS", help="SVG with the target in the same poses."),
    frames: str = typer.Argument(..., metavar="FRAMES", help=FRAMES_HELP),
    out: str = typer.Option(..., "--out", "-o", help="Folder for the frames."),
    animation: Optional[str] = typer.Option(None, "--animation", help="Also write one animated SVG."),
    layered: Optional[str] = typer.Option(None, "--layered", help="Also write one Inkscape file, a layer per frame."),
    motion: Optional[str] = typer.Option(None, "--motion", help="Also save the captured motion (JSON)."),
    lottie: Optional[str] = LOTTIE,
    fps: float = typer.Option(12.0, "--fps", help="Frames per second of the animation."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="Print nothing but errors."),
    force: bool = FORCE,
    skip_bad_frames: bool = SKIP,
    workers: int = WORKERS,
):
    """Retarget with the default pipeline, without a job file."""
    from .config import parse_job

    data = {"source": {"keys": source_keys, "frames": frames}, "target": {"keys": target_keys},
            "output": {"frames": out, "animation": animation, "layered": layered, "motion": motion, "lottie": lottie,
                       "fps": fps}}
    try:
        _run(parse_job(data, os.getcwd(), "command line"), quiet, force, skip_bad_frames, workers)
    except SvgRetargetError as exc:
        _fail(exc)


@app.command(cls=Command)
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

    from . import api
    from .config import load_job, parse_job

    try:
        if len(inputs) == 1 and inputs[0].lower().endswith((".yaml", ".yml")):
            spec = load_job(inputs[0])
        elif len(inputs) == 2:
            spec = parse_job({"source": {"keys": inputs[0], "frames": inputs[1]},
                              "target": {"keys": inputs[0]}, "output": {"motion": out}},
                             os.getcwd(), "command line")
        else:
            raise typer.BadParameter("give a job file, or the source keys and the frames")
        spec = dataclasses.replace(spec, force=force, skip_bad_frames=skip_bad_frames, workers=workers)
        bar = _Progress(quiet)
        try:
            job = api.capture(spec, out, bar)
        finally:
            bar.close()
        _report(job, quiet, f"captured {job.fit.weights.shape[0]} frames to {out}")
    except SvgRetargetError as exc:
        _fail(exc)


@app.command(cls=Command)
def apply(
    motion_file: str = typer.Argument(..., metavar="MOTION.json", help="A motion saved by capture."),
    target_keys: str = typer.Argument(..., metavar="TARGET_KEYS", help="SVG with the target in the source's key poses."),
    out: Optional[str] = typer.Option(None, "--out", "-o", help="Folder for the frames."),
    animation: Optional[str] = typer.Option(None, "--animation", help="Also write one animated SVG."),
    layered: Optional[str] = typer.Option(None, "--layered", help="Also write one Inkscape file, a layer per frame."),
    lottie: Optional[str] = LOTTIE,
    fps: float = typer.Option(12.0, "--fps", help="Frames per second of the animation."),
    precision: int = typer.Option(3, "--precision", help="Decimal places of coordinates."),
    polyline: bool = typer.Option(False, "--polyline", help="Write polygons instead of Béziers."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="Print nothing but errors."),
    force: bool = FORCE,
):
    """Retarget a saved motion onto a target, without capturing again."""
    from . import api
    from .config import OutputSpec

    try:
        bar = _Progress(quiet)
        try:
            output = OutputSpec(frames=out, animation=animation, layered=layered, fps=fps, lottie=lottie)
            job = api.apply(motion_file, target_keys, output,
                            {"precision": precision, "curves": "polyline" if polyline else "bezier"},
                            force, bar, os.getcwd())
        finally:
            bar.close()
        _report(job, quiet)
    except SvgRetargetError as exc:
        _fail(exc)


@app.command(cls=Command)
def batch(
    jobs: Optional[List[str]] = typer.Argument(None, metavar="JOB.yaml ...", help="Job files, globs of them "
                                               "(quoted), or batch files (YAML: a list of job files)."),
    motions: Optional[str] = typer.Option(None, "--motions", help="Glob of motion files (JSON) to apply ..."),
    targets: Optional[str] = typer.Option(None, "--targets", help="... to every target of this glob ..."),
    out: Optional[str] = typer.Option(None, "--out", "-o", help="... into OUT/<motion>/<target>/."),
    animation: bool = typer.Option(False, "--animation", help="With --motions: also write animation.svg there."),
    fps: float = typer.Option(12.0, "--fps", help="With --motions: frames per second of the animation."),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="tcp://HOST:PORT of a running Dask "
                                            "scheduler (default: a local cluster)."),
    workers: int = typer.Option(0, "--workers", "-j", min=0, help="Worker processes of the local cluster; "
                                "0: one per core."),
    resume: bool = typer.Option(False, "--resume", help="Skip jobs whose outputs are complete and unchanged."),
    report: Optional[str] = typer.Option(None, "--report", help="Write a JSON report: per job status, "
                                         "seconds, frames, error."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="Print nothing but errors."),
    force: bool = FORCE,
):
    """Run many jobs (or every motion on every target) on Dask: a local cluster or a scheduler."""
    from . import batch as b

    try:
        import distributed  # noqa: F401
    except ImportError:
        typer.echo(f"error: {b.INSTALL_HINT}", err=True)
        raise typer.Exit(1)
    if scheduler and workers:
        raise typer.BadParameter("--workers sizes the local cluster; a running scheduler has its own workers")
    try:
        if report:
            from .io import manifest

            manifest.check([report], force)
        todo = b.collect(jobs or [], motions, targets, out, animation, fps)
        bar = b.Progress(len(todo), quiet)
        try:
            results = b.run_batch(todo, scheduler, workers, force, resume, bar)
        finally:
            bar.close()
        if report:
            b.write_report(report, results, force)
    except SvgRetargetError as exc:
        _fail(exc)
    failed = [r for r in results if r.status == "failed"]
    for r in failed:
        typer.echo(f"error: {r.job}: {r.error}", err=True)
    if not quiet:
        counts = {s: sum(r.status == s for r in results) for s in ("done", "skipped", "failed")}
        typer.echo(f"{len(results)} jobs: " + ", ".join(f"{n} {s}" for s, n in counts.items() if n))
    raise typer.Exit(1 if failed else 0)


@app.command(cls=Command)
def keys(
    frames: str = typer.Argument(..., metavar="FRAMES", help=FRAMES_HELP),
    k: int = typer.Option(..., "-k", "--keys", min=1, help="How many key poses to choose."),
    out: str = typer.Option(..., "--out", "-o", help="The Inkscape file to write (key_poses.svg)."),
    method: str = typer.Option("greedy", "--method", help="greedy (forward selection and exchanges on the fit "
                               "error; measured better) or kmedoids."),
    samples: int = typer.Option(64, "--samples", min=16, help="Points per outline in the search."),
    search_frames: int = typer.Option(240, "--search-frames", min=1, help="Search at most this many frames, "
                                      "spread evenly over a longer clip (the table is on all)."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="Print nothing but errors."),
    force: bool = FORCE,
    skip_bad_frames: bool = SKIP,
):
    """Suggest K key poses of a clip; write a layer per pose (the frame aligned to the first) to draw the target over."""
    from . import keys as kp

    if method not in ("greedy", "kmedoids"):
        raise typer.BadParameter("--method: greedy or kmedoids")
    try:
        kp.check_output(out, force)  # before the search, which takes a while
        suggestion, source, page, skipped = kp.suggest(frames, k, method, samples, skip_bad=skip_bad_frames,
                                                        search_frames=search_frames)
        kp.write_key_poses(out, suggestion, source, page, force)
    except SvgRetargetError as exc:
        _fail(exc)
    for label, reason in skipped:
        typer.echo(f"warning: skipped frame {label!r}: {reason}", err=True)
    if not quiet:
        for line in kp.table_lines(suggestion):
            typer.echo(line)
        typer.echo(f"wrote {out}: {k} key poses (frames {', '.join(map(str, suggestion.frames))})")


@app.command(cls=Command)
def preview(
    job_file: str = typer.Argument(..., metavar="JOB.yaml", help="The job file."),
    out: str = typer.Option(..., "--out", "-o", help="The HTML file to write."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="Print nothing but errors."),
    force: bool = FORCE,
):
    """Write one self-contained HTML page: source and retargeted animation side by side."""
    import dataclasses

    from .config import check_job, load_job
    import numpy as np

    from .io import manifest
    from .io.preview import drawing_parts, preview_html
    from .pipeline import Job, StageRegistry, run_from

    try:
        spec = load_job(job_file)
        reg = StageRegistry.installed()
        writers = [s for s in spec.pipeline if "written" in reg.get(s.use).provides]
        steps = tuple(s for s in spec.pipeline if s not in writers)
        path = os.path.abspath(out)
        check_job(spec, force, job_file, outputs=[path])
        bar = _Progress(quiet)
        try:
            job = run_from(Job(spec=dataclasses.replace(spec, pipeline=steps), progress=bar), reg)
        finally:
            bar.close()
        from .outputs import output_frames

        wcfg = writers[0].config if writers else reg.get("write").Config()
        outs = output_frames(job, wcfg)
        drawn = list(job.frames)
        kept = [drawn[n - 1] for n in job.frame_numbers]
        text = preview_html(job.page, [drawing_parts(d) for d in kept], outs,
                            [drawing_parts(d) for d in job.source_keys.layers],
                            [drawing_parts(d) for d in job.target_keys.layers],
                            list(job.frame_labels), job.fit.error, spec.output.fps,
                            f"svgretarget preview: {os.path.basename(job_file)}",
                            rotation=np.angle(job.fit.scale[:, 0]), margin=job.fit.margin)
        manifest.write_file(path, text, force, seal=True)
        if not quiet:
            typer.echo(f"wrote {out} ({len(outs)} frames)")
    except SvgRetargetError as exc:
        _fail(exc)


@app.command(cls=Command)
def inspect(
    svg_file: str = typer.Argument(..., metavar="FILE", help="An SVG file (or .svgz)."),
    out: Optional[str] = typer.Option(None, "--out", "-o", help="Also write what was read as a plain SVG."),
    force: bool = FORCE,
):
    """Show what is read of an SVG file: per layer or frame its parts and what was left out."""
    from .io import manifest
    from .io.inspection import listing, plain_svg, read_for_inspection

    try:
        if out:
            manifest.check([out], force)
        doc = read_for_inspection(svg_file)
        typer.echo("\n".join(listing(doc)))
        if out:
            manifest.write_file(out, plain_svg(doc.page, list(doc.layers)), force, seal=True)
    except SvgRetargetError as exc:
        _fail(exc)


@app.command(cls=Command)
def validate(job_file: str = typer.Argument(..., metavar="JOB.yaml", help="The job file."), force: bool = FORCE):
    """Check a job file without running it."""
    from .config import check_job, load_job

    try:
        spec = load_job(job_file)
        check_job(spec, force, job_file)
    except SvgRetargetError as exc:
        _fail(exc)
    typer.echo(f"{job_file}: ok ({len(spec.pipeline)} stages: {', '.join(s.use for s in spec.pipeline)})")


@app.command(cls=Command)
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
        typer.echo(f"    reads {', '.join(cls.requires)}; provides {', '.join(cls.provides)}")
        for opt, tp, default, help_ in describe(cls.Config):
            typer.echo(f"    {opt}: {tp} = {default!r}  {help_}")


inkscape_app = typer.Typer(cls=Group, no_args_is_help=True, help="The Inkscape effect: Extensions > Animation > Retarget.")
app.add_typer(inkscape_app, name="inkscape")


@inkscape_app.command("install", cls=Command)
def inkscape_install(
    dir: Optional[str] = typer.Option(None, "--dir", help="The extensions folder (default: Inkscape's user "
                                      "extensions folder; see docs/inkscape.md)."),
    force: bool = FORCE,
):
    """Install the effect into Inkscape's user extensions folder; it will run this svgretarget."""
    from . import inkscape

    try:
        written = inkscape.install(dir, force=force)
    except SvgRetargetError as exc:
        _fail(exc)
    for path in written:
        typer.echo(f"wrote {path}")
    typer.echo(f"restart Inkscape, then: Extensions > Animation > Retarget (runs {sys.executable})")


@inkscape_app.command("document", cls=Command)
def inkscape_document(
    source_keys: str = typer.Argument(..., metavar="SOURCE_KEYS", help="SVG with the source key poses as layers."),
    frames: str = typer.Argument(..., metavar="FRAMES", help="SVG with the source frames as layers."),
    target_keys: str = typer.Argument(..., metavar="TARGET_KEYS", help="SVG with the target in the same poses."),
    out: str = typer.Option(..., "--out", "-o", help="The document to write."),
    force: bool = FORCE,
):
    """Put three keyframe files into one document for the effect: a top-level layer each."""
    from . import inkscape

    try:
        inkscape.combine_files(source_keys, frames, target_keys, out, force)
    except SvgRetargetError as exc:
        _fail(exc)
    typer.echo(f"wrote {out}")


@inkscape_app.command("effect", cls=Command)
def inkscape_effect(
    document: str = typer.Argument(..., metavar="DOCUMENT.svg", help="A document with the layers 'source keys', "
                                   "'source frames', 'target keys'."),
    out: str = typer.Option(..., "--out", "-o", help="The layered file to write: a layer per frame."),
    method: str = typer.Option("multiscale", "--method", help="multiscale, single or nearest."),
    J: int = typer.Option(0, "--J", min=0, help="At most J non-zero weights per band; 0: all keys."),
    samples: int = typer.Option(256, "--samples", min=8, help="Points per outline."),
    fps: float = typer.Option(12.0, "--fps", help="Frames per second."),
    force: bool = FORCE,
):
    """What the effect runs on the open document (also usable on a saved one)."""
    from . import inkscape

    try:
        inkscape.run_effect(document, out, method, J or None, samples, fps, force)
    except SvgRetargetError as exc:
        _fail(exc)


def entry() -> None:
    """Console entry point: usage errors exit 2, job and input errors 1."""
    app()


if __name__ == "__main__":  # pragma: no cover
    entry()
