"""Promises the program makes and now keeps (issue #21): nothing the user owns is overwritten, by
any command that writes, and the refusal comes before the work; the project's own shipped files
are its own; a job is checked before anything runs; one table of output kinds serves every check;
batch output folders cannot collide; provenance that Inkscape reads without a warning."""

from __future__ import annotations

import dataclasses
import importlib.util
import os
import shutil
import subprocess

import pytest
from typer.testing import CliRunner

from svgretarget.cli import app

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CLIP = os.path.join(ROOT, "examples", "clip")
runner = CliRunner()
MINE = "<svg xmlns='http://www.w3.org/2000/svg'><!-- my own drawing --></svg>\n"


def invoke(*args):
    res = runner.invoke(app, [str(a) for a in args])
    return res.exit_code, res.output


def one_line_error(code, out, *needles):
    lines = out.strip().splitlines()
    assert code == 1 and len(lines) == 1 and lines[0].startswith("error: "), out
    for n in needles:
        assert str(n) in lines[0], (n, lines[0])


class Stub:
    """Stands in for a command's work: it must not be called once the output is refused."""

    def __init__(self):
        self.called = False

    def __call__(self, *args, **kwargs):
        self.called = True
        raise AssertionError("the work started before the output was checked")


# --- every command that writes: refused before the work, the user's file left as it was -------

def _motion(hop, tmp_path):
    path = tmp_path / "m.json"
    assert invoke("capture", "-q", hop / "job.yaml", "-o", path)[0] == 0
    return path


# (command line, the file it would write over, the function doing its work)
WRITERS = {
    "run": (lambda hop, tmp: ["run", hop / "job.yaml"], lambda hop, tmp: hop / "out" / "frames" / "frame-0003.svg",
            "svgretarget.runner.run_from"),
    "retarget": (lambda hop, tmp: ["retarget", hop / "source_keys.svg", hop / "target_keys.svg",
                                   hop / "source_frames.svg", "-o", tmp / "r"],
                 lambda hop, tmp: tmp / "r" / "frame-0001.svg", "svgretarget.runner.run_from"),
    "retarget --lottie": (lambda hop, tmp: ["retarget", hop / "source_keys.svg", hop / "target_keys.svg",
                                            hop / "source_frames.svg", "-o", tmp / "r", "--lottie", tmp / "a.json"],
                          lambda hop, tmp: tmp / "a.json", "svgretarget.runner.run_from"),
    "capture": (lambda hop, tmp: ["capture", hop / "job.yaml", "-o", tmp / "m.json"], lambda hop, tmp: tmp / "m.json",
                "svgretarget.api.run_from"),
    "apply": (lambda hop, tmp: ["apply", _motion(hop, tmp), hop / "target_keys.svg", "-o", tmp / "a"],
              lambda hop, tmp: tmp / "a" / "frame-0002.svg", "svgretarget.api.run_from"),
    "keys": (lambda hop, tmp: ["keys", hop / "source_frames.svg", "-k", "3", "-o", tmp / "k.svg"],
             lambda hop, tmp: tmp / "k.svg", "svgretarget.keys.suggest"),
    "preview": (lambda hop, tmp: ["preview", hop / "job.yaml", "-o", tmp / "p.html"], lambda hop, tmp: tmp / "p.html",
                "svgretarget.pipeline.run_from"),
    "inspect": (lambda hop, tmp: ["inspect", hop / "source_keys.svg", "-o", tmp / "r.svg"],
                lambda hop, tmp: tmp / "r.svg", "svgretarget.io.inspection.read_for_inspection"),
    "inkscape document": (lambda hop, tmp: ["inkscape", "document", hop / "source_keys.svg", hop / "source_frames.svg",
                                            hop / "target_keys.svg", "-o", tmp / "mine.svg"],
                          lambda hop, tmp: tmp / "mine.svg", "svgretarget.inkscape.parse_svg"),
    "inkscape effect": (lambda hop, tmp: ["inkscape", "effect", hop / "source_frames.svg", "-o", tmp / "f.svg"],
                        lambda hop, tmp: tmp / "f.svg", "svgretarget.inkscape.effect_job"),
    "inkscape install": (lambda hop, tmp: ["inkscape", "install", "--dir", tmp / "ext"],
                         lambda hop, tmp: tmp / "ext" / "svgretarget_retarget.py", None),
}


@pytest.mark.parametrize("name", sorted(WRITERS))
def test_no_command_writes_over_a_file_it_did_not_write(name, hop, tmp_path, monkeypatch):
    args, target, work = WRITERS[name]
    args = args(hop, tmp_path)  # before the stub: apply's motion is made for real
    path = target(hop, tmp_path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(MINE)
    stub = Stub()
    if work:
        monkeypatch.setattr(work, stub)
    code, out = invoke(*args)
    one_line_error(code, out, "will not overwrite", path.name, "--force")
    assert path.read_text() == MINE and not stub.called


@pytest.mark.skipif(importlib.util.find_spec("distributed") is None, reason="needs the dask extra")
def test_batch_report_is_checked_before_the_batch(hop, tmp_path, monkeypatch):
    report = tmp_path / "report.json"
    report.write_text("{}")
    stub = Stub()
    monkeypatch.setattr("svgretarget.batch.collect", stub)
    code, out = invoke("batch", hop / "job.yaml", "--report", report)
    one_line_error(code, out, "will not overwrite", "report.json")
    assert report.read_text() == "{}" and not stub.called


def test_inspect_and_inkscape_document_replace_their_own_files_only(hop, tmp_path):
    sk, sf, tk = (hop / n for n in ("source_keys.svg", "source_frames.svg", "target_keys.svg"))
    for args, out in ((["inspect", sk, "-o"], tmp_path / "r.svg"),
                      (["inkscape", "document", sk, sf, tk, "-o"], tmp_path / "doc.svg")):
        assert invoke(*args, out)[0] == 0
        first = out.read_bytes()
        assert invoke(*args, out)[0] == 0 and out.read_bytes() == first  # ours: replaced
        (tmp_path / ".svgretarget-manifest.json").unlink()
        assert invoke(*args, out)[0] == 0  # still ours without the manifest: its seal says so
        out.write_text(out.read_text().replace("<path", "<path class='touched'", 1))
        code, msg = invoke(*args, out)
        one_line_error(code, msg, "will not overwrite", out.name)
        assert "touched" in out.read_text()
        assert invoke(*args, out, "--force")[0] == 0 and out.read_bytes() == first


# --- the project's own files are its own: the README's clip workflow works first time --------

def test_the_shipped_key_pose_file_is_svgretargets_own():
    from svgretarget.io import manifest, provenance

    shipped = os.path.join(CLIP, "key_poses.svg")
    assert provenance.sealed(shipped) and manifest.foreign([shipped]) == []
    # the target keys drawn over it are not (make_example.py draw stands in for the artist)
    assert manifest.foreign([os.path.join(CLIP, "target_keys.svg")]) != []


def test_readme_clip_workflow_writes_over_the_shipped_key_poses(tmp_path, monkeypatch):
    # `svgretarget keys examples/clip/hop.gif -k 3 -o examples/clip/key_poses.svg` on a fresh
    # copy (no manifest); the search is stood in for by its result, frames 8, 12, 23 (bench/keys
    # and tests/test_keys.py test the search): the file written is the shipped one, byte for byte
    pytest.importorskip("PIL")
    pytest.importorskip("skimage")  # the raster extra traces the GIF
    from svgretarget import keys as kp
    from svgretarget.io.frames import open_frames
    from svgretarget.stages.trace import TraceConfig, TracedFrames

    for name in ("hop.gif", "key_poses.svg"):
        shutil.copy(os.path.join(CLIP, name), tmp_path / name)
    shipped = (tmp_path / "key_poses.svg").read_bytes()

    def suggest(frames, k, *args, **kwargs):
        source = TracedFrames(open_frames(frames, True), TraceConfig().settings())
        chosen = (8, 12, 23)
        return kp.KeySuggestion(k, "greedy", chosen, tuple(f"frame {n}" for n in chosen), ()), source, source.page, ()

    monkeypatch.setattr(kp, "suggest", suggest)
    code, out = invoke("keys", tmp_path / "hop.gif", "-k", "3", "-o", tmp_path / "key_poses.svg")
    assert code == 0, out
    assert (tmp_path / "key_poses.svg").read_bytes() == shipped
    # once drawn in, it is the artist's: refused, before the search
    (tmp_path / "key_poses.svg").write_bytes(shipped.replace(b"/>\n  </g>", b"><path d='M0 0h9v9z'/></g>\n  </g>", 1))
    (tmp_path / ".svgretarget-manifest.json").unlink()
    monkeypatch.setattr(kp, "suggest", Stub())
    code, out = invoke("keys", tmp_path / "hop.gif", "-k", "3", "-o", tmp_path / "key_poses.svg")
    one_line_error(code, out, "will not overwrite", "key_poses.svg")


# --- a job is checked before anything runs --------------------------------------------------

def _job(hop, text):
    (hop / "j.yaml").write_text(text)
    return hop / "j.yaml"


@pytest.mark.parametrize("sources, key, needle", [
    ("{keys: source_keys.svg, frames: gone.svg}", "source.frames", "gone.svg: no such file"),
    ("{keys: gone.svg, frames: source_frames.svg}", "source.keys", "gone.svg: no such file"),
    ("{keys: source_keys.svg, frames: 'nothing/*.svg'}", "source.frames", "no files match this pattern"),
])
def test_validate_and_run_name_a_missing_input_by_its_key(hop, sources, key, needle):
    job = _job(hop, f"source: {sources}\ntarget: {{keys: target_keys.svg}}\noutput: {{frames: out/frames}}\n")
    for args in (["validate"], ["run"], ["preview", "-o", hop / "out" / "p.html"],
                 ["capture", "-o", hop / "out" / "m.json"]):
        code, out = invoke(*args, job)
        one_line_error(code, out, key, needle)
    assert not (hop / "out").exists()


def test_validate_names_a_folder_given_as_target_keys_and_what_run_would_overwrite(hop):
    (hop / "dir.svg").mkdir()
    job = _job(hop, "source: {keys: source_keys.svg, frames: source_frames.svg}\ntarget: {keys: dir.svg}\n"
                    "output: {frames: out/frames, animation: out/anim.svg}\n")
    one_line_error(*invoke("validate", job), "target.keys", "dir.svg: is a folder")
    job = _job(hop, "source: {keys: source_keys.svg, frames: source_frames.svg}\ntarget: {keys: target_keys.svg}\n"
                    "output: {frames: out/frames, animation: out/anim.svg}\n")
    (hop / "out").mkdir()
    (hop / "out" / "anim.svg").write_text(MINE)
    one_line_error(*invoke("validate", job), "will not overwrite", "anim.svg", "--force")
    code, out = invoke("validate", "--force", job)
    assert code == 0 and "ok" in out


@pytest.mark.skipif(os.geteuid() == 0 if hasattr(os, "geteuid") else True, reason="root reads every file")
def test_validate_names_an_unreadable_input(hop):
    os.chmod(hop / "source_frames.svg", 0)
    try:
        job = _job(hop, "source: {keys: source_keys.svg, frames: source_frames.svg}\n"
                        "target: {keys: target_keys.svg}\noutput: {frames: out}\n")
        one_line_error(*invoke("validate", job), "source.frames", "cannot read")
    finally:
        os.chmod(hop / "source_frames.svg", 0o644)


# --- one table of output kinds --------------------------------------------------------------

def _pjob(hop, **output):
    from svgretarget.config import parse_job
    from svgretarget.pipeline import Job

    data = {"source": {"keys": "source_keys.svg", "frames": "source_frames.svg"},
            "target": {"keys": "target_keys.svg"}, "output": output}
    return Job(spec=dataclasses.replace(parse_job(data, str(hop)), workers=1))


def test_every_output_kind_is_planned(hop):
    # video and PNG outputs are refused at planning without the render extra
    for module in ("resvg_py", "PIL", "imageio", "imageio_ffmpeg"):
        pytest.importorskip(module)
    from svgretarget.output_kinds import planned_paths

    pjob = _pjob(hop, frames="o/f", png="o/p", animation="o/a.svg", layered="o/l.svg", lottie="o/l.json",
                 motion="o/m.json", video="o/v.mp4")
    planned = {os.path.relpath(p, hop) for p in planned_paths(pjob)}
    assert {"o/f/frame-0024.svg", "o/p/frame-0024.png", "o/a.svg", "o/l.svg", "o/l.json", "o/m.json",
            "o/v.mp4"} <= planned and len(planned) == 2 * 24 + 5


def test_two_jobs_writing_one_lottie_file_clash(hop, tmp_path):
    from svgretarget import batch as b

    for name in ("a", "b"):
        (hop / f"{name}.yaml").write_text("source: {keys: source_keys.svg, frames: source_frames.svg}\n"
                                          f"target: {{keys: target_keys.svg}}\noutput: {{frames: out/{name}, "
                                          "lottie: out/anim.json}\n")
    with pytest.raises(b.ConfigError, match=r"b.yaml: writes .*anim.json, as .*a.yaml does"):
        b.validate(b.collect([str(hop / "a.yaml"), str(hop / "b.yaml")]))


def test_resume_knows_lottie_outputs(hop):
    from svgretarget import batch as b

    job = hop / "job.yaml"
    job.write_text(job.read_text().replace("  animation: out/animation.svg", "  lottie: out/anim.json"))
    (bj,) = b.collect([str(job)])
    assert b.run_one(bj).status == "done"
    assert b.run_one(bj, resume=True).status == "skipped"
    (hop / "out" / "anim.json").unlink()
    assert not b.outputs_complete(b.spec_of(bj))
    assert b.run_one(bj, resume=True).status == "done" and (hop / "out" / "anim.json").exists()


def test_a_kind_added_to_the_table_is_seen_by_run_validate_and_resume(hop, monkeypatch):
    from svgretarget import batch as b
    from svgretarget import output_kinds

    (bj,) = b.collect([str(hop / "job.yaml")])
    assert b.run_one(bj).status == "done"
    assert b.outputs_complete(b.spec_of(bj))
    toy = output_kinds.OutputKind("toy", "frames", True, False, lambda folder, numbers: [os.path.join(folder, "toy.txt")])
    monkeypatch.setattr(output_kinds, "KINDS", output_kinds.KINDS + (toy,))
    assert not b.outputs_complete(b.spec_of(bj))  # --resume: its file is missing
    (hop / "out" / "frames" / "toy.txt").write_text("mine")
    one_line_error(*invoke("validate", hop / "job.yaml"), "will not overwrite", "toy.txt")
    monkeypatch.setattr("svgretarget.runner.run_from", Stub())
    one_line_error(*invoke("run", hop / "job.yaml"), "will not overwrite", "toy.txt")


# --- batch: motion x target folders that cannot collide -------------------------------------

def test_batch_folders_of_files_with_one_name_do_not_collide(hop, tmp_path):
    from svgretarget import batch as b

    motion = _motion(hop, tmp_path)
    for name in ("hop", "walker"):  # as in examples/*/motion.json and examples/*/target_keys.svg
        (tmp_path / "ex" / name).mkdir(parents=True)
        shutil.copy(motion, tmp_path / "ex" / name / "motion.json")
        shutil.copy(hop / "target_keys.svg", tmp_path / "ex" / name / "target_keys.svg")
    jobs = b.collect([], str(tmp_path / "ex/*/motion.json"), str(tmp_path / "ex/*/target_keys.svg"),
                     str(tmp_path / "OUT"))
    assert [os.path.relpath(j.out, tmp_path / "OUT") for j in jobs] == [
        "hop-motion/hop-target_keys", "hop-motion/walker-target_keys",
        "walker-motion/hop-target_keys", "walker-motion/walker-target_keys"]
    assert len(b.validate(jobs)) == 4  # no clash
    assert b.run_one(jobs[1]).status == "done"
    assert len(os.listdir(tmp_path / "OUT" / "hop-motion" / "walker-target_keys")) == 24 + 1
    # unique stems keep their plain names
    assert b.folder_names(["m/a.json", "m/b.json"]) == {"m/a.json": "a", "m/b.json": "b"}
    # folder-made names that meet another file's: a numbered suffix
    names = b.folder_names(["p/a-b/c.svg", "q/c.svg", "a/b-c.svg", "r/b-c.svg"])
    assert sorted(names.values()) == ["a-b-c", "a-b-c-2", "q-c", "r-b-c"]


# --- provenance that Inkscape reads silently, and that the project reads back ----------------

@pytest.mark.parametrize("name", ["frames/frame-0001.svg", "layered.svg", "animation.svg"])
def test_inkscape_prints_no_warning_about_the_provenance(need, hop, tmp_path, name):
    inkscape = shutil.which("inkscape")
    need("inkscape", inkscape)
    from svgretarget.io.provenance import read_metadata, sealed

    job = hop / "job.yaml"
    job.write_text(job.read_text().replace("  animation: out/animation.svg",
                                           "  animation: out/animation.svg\n  layered: out/layered.svg"))
    assert invoke("run", "-q", job)[0] == 0
    path = hop / "out" / name
    res = subprocess.run([inkscape, str(path), "--export-type=png", f"--export-filename={tmp_path / 'x.png'}"],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0 and (tmp_path / "x.png").stat().st_size > 0
    said = res.stdout + res.stderr
    assert "svgretarget" not in said and "metadata" not in said, said
    if name != "animation.svg":  # Inkscape does not know SMIL: it names svg:animate, not ours
        assert "unknown type" not in said, said
    text = path.read_text()
    assert read_metadata(text)["job"].startswith("sha256:") and sealed(str(path))
