"""Bad input gets a one-line error naming the file, layer or key; nothing on disk is lost."""

import os
import time

import pytest
from typer.testing import CliRunner

from svgretarget.cli import app

runner = CliRunner()



def snapshot(folder):
    out = {}
    for dirpath, _, files in os.walk(folder):
        for f in files:
            p = os.path.join(dirpath, f)
            with open(p, "rb") as fh:
                out[os.path.relpath(p, folder)] = fh.read()
    return out


def run(*args):
    res = runner.invoke(app, list(args))
    return res.exit_code, res.output


def assert_one_line_error(code, out, *needles):
    assert code == 1, out
    lines = out.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), out
    assert "Traceback" not in out
    for n in needles:
        assert n in lines[0], (n, lines[0])


def _job(hop, **files):
    keys = files.get("keys", "source_keys.svg")
    frames = files.get("frames", "source_frames.svg")
    target = files.get("target", "target_keys.svg")
    (hop / "j.yaml").write_text(f"source: {{keys: {keys}, frames: {frames}}}\ntarget: {{keys: {target}}}\n"
                                "output: {frames: out/frames, animation: out/anim.svg}\n")
    return str(hop / "j.yaml")


@pytest.mark.parametrize("name, content, needle", [
    ("missing.svg", None, "no such file"),
    ("binary.svg", b"\x89PNG\r\n\x1a\n\x00\x00\x00", "not an SVG file (a PNG image)"),
    ("empty.svg", b"", "the file is empty"),
    ("page.svg", b"<html><body>hi</body></html>", "not an SVG file"),
    ("broken.svg", b"<svg xmlns='http://www.w3.org/2000/svg'>\n<g>\n<path d='M0 0'>\n</svg>", "bad.svg:4:"),
    ("nopaths.svg", b"<svg xmlns='http://www.w3.org/2000/svg'><g id='pose'><text>x</text></g></svg>",
     "layer 'pose' has no drawable paths"),
])
def test_bad_source_key_files(hop, name, content, needle):
    if content is not None:
        (hop / name).write_bytes(content)
    if name == "broken.svg":
        os.rename(hop / name, hop / "bad.svg")
        name = "bad.svg"
    before = snapshot(hop)
    code, out = run("run", _job(hop, keys=name))
    assert_one_line_error(code, out, name, needle)
    assert snapshot(hop) == {**before, "j.yaml": before.get("j.yaml", (hop / "j.yaml").read_bytes())}


def test_folder_given_as_file(hop):
    (hop / "dir.svg").mkdir()
    code, out = run("run", _job(hop, target="dir.svg"))
    assert_one_line_error(code, out, "dir.svg", "is a folder")


def test_part_count_mismatch_names_both_layers(hop):
    text = (hop / "target_keys.svg").read_text()
    i = text.index('<path id="squash-eye"')
    j = text.index("/>", i) + 2
    (hop / "target_keys.svg").write_text(text[:i] + text[j:])
    job = _job(hop)
    before = snapshot(hop)
    code, out = run("run", job)
    assert_one_line_error(code, out, "layer 'squash' has 1 parts", "layer 'rest' has 2")
    assert snapshot(hop) == before


@pytest.mark.parametrize("d, needle", [
    ("M10,10 L10,10 L10,10 Z", "single point"),
    ("M0,0 L10,10 L20,20 Z", "all its points lie on one line"),
    ("M0,0 L10,nan L20,0 Z", "NaN or infinite"),
    ("M0,0 L10,1e999 L20,0 Z", "NaN or infinite"),
])
def test_degenerate_or_nan_outlines_name_the_layer(hop, d, needle):
    (hop / "k.svg").write_text("<svg xmlns='http://www.w3.org/2000/svg' "
                               "xmlns:inkscape='http://www.inkscape.org/namespaces/inkscape'>"
                               "<g inkscape:groupmode='layer' inkscape:label='rest'><path d='M0,0 L5,0 L5,5 Z'/></g>"
                               "<g inkscape:groupmode='layer' inkscape:label='squash'>"
                               f"<path id='body' d='{d}'/></g>"
                               "<g inkscape:groupmode='layer' inkscape:label='stretch'><path d='M0,0 L5,0 L5,5 Z'/></g></svg>")
    job = _job(hop, keys="k.svg")
    before = snapshot(hop)
    code, out = run("run", job)
    assert_one_line_error(code, out, "k.svg", "layer 'squash'", needle)
    assert snapshot(hop) == before


def test_nan_in_transform_names_the_layer(hop):
    text = (hop / "source_keys.svg").read_text().replace('id="layer2"', 'id="layer2" transform="scale(nan)"')
    (hop / "source_keys.svg").write_text(text)
    job = _job(hop)
    before = snapshot(hop)
    code, out = run("run", job)
    assert_one_line_error(code, out, "source_keys.svg", "layer 'squash'", "transform")
    assert snapshot(hop) == before


def test_billion_laughs_is_refused_quickly(hop):
    ents = "".join(f'<!ENTITY l{i} "{"&l%d;" % (i - 1) * 10 if i else "lol"}">' for i in range(10))
    (hop / "lol.svg").write_text(f'<?xml version="1.0"?><!DOCTYPE svg [{ents}]>'
                                 "<svg xmlns='http://www.w3.org/2000/svg'><g><text>&l9;</text></g></svg>")
    t0 = time.perf_counter()
    code, out = run("run", _job(hop, keys="lol.svg"))
    assert time.perf_counter() - t0 < 5  # generous: a refusal, not an expansion
    assert_one_line_error(code, out, "lol.svg", "refused unsafe XML")


def test_external_entity_is_never_read(hop, tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("M0,0 L9,0 L9,9 Z")
    (hop / "xxe.svg").write_text(f'<?xml version="1.0"?><!DOCTYPE svg [<!ENTITY x SYSTEM "file://{secret}">]>'
                                 "<svg xmlns='http://www.w3.org/2000/svg'><g><path d='&x;'/></g></svg>")
    atime = os.stat(secret).st_atime_ns
    job = _job(hop, keys="xxe.svg")
    before = snapshot(hop)
    code, out = run("run", job)
    assert snapshot(hop) == before
    assert_one_line_error(code, out, "xxe.svg", "refused unsafe XML")
    assert os.stat(secret).st_atime_ns == atime


@pytest.mark.parametrize("yaml_text, needles", [
    ("source: {keys: a.svg\n", ["j.yaml", "YAML syntax error at line"]),
    ("source: {keys: a.svg, frames: b.svg}\ntarget: {keys: c.svg}\noutput: {frame: o}\n",
     ["output.frame: unknown key (did you mean 'frames'?)"]),
    ("source: {keys: 3, frames: b.svg}\ntarget: {keys: c.svg}\noutput: {frames: o}\n",
     ["source.keys: expected a string or a mapping with frames (and optional align), got 3"]),
    ("source: {keys: a.svg, frames: b.svg}\ntarget: {keys: c.svg}\noutput: {frames: o}\npipeline: [load, smoothen]\n",
     ["pipeline[1].use: unknown stage 'smoothen'", "installed: bbox, fourier, load"]),
    ("source: {keys: a.svg, frames: b.svg}\ntarget: {keys: c.svg}\noutput: {frames: o}\n"
     "pipeline: [load, {use: sample, with: {N: 64}}]\n",
     ["pipeline[1].with.N: unknown key; allowed: samples"]),
])
def test_yaml_problems(hop, yaml_text, needles):
    (hop / "j.yaml").write_text(yaml_text)
    before = snapshot(hop)
    code, out = run("run", str(hop / "j.yaml"))
    assert code == 1 and out.startswith("error: ") and "Traceback" not in out
    assert snapshot(hop) == before
    for n in needles:
        assert n in out, (n, out)


def test_foreign_files_are_never_overwritten(hop):
    out = hop / "out" / "frames"
    out.mkdir(parents=True)
    (out / "frame-0003.svg").write_text("my own drawing")
    before = snapshot(hop)
    code, msg = run("run", _job(hop))
    assert_one_line_error(code, msg, "will not overwrite", "frame-0003.svg", "--force")
    assert snapshot(hop) == {**before, "j.yaml": (hop / "j.yaml").read_bytes()}
    code, msg = run("run", "--force", _job(hop))
    assert code == 0 and (out / "frame-0003.svg").read_text() != "my own drawing"


def test_own_files_are_replaced_but_hand_edits_are_kept(hop):
    job = _job(hop)
    assert run("run", "-q", job)[0] == 0
    assert run("run", "-q", job)[0] == 0  # our own files: replaced without --force
    f = hop / "out" / "frames" / "frame-0002.svg"
    f.write_text(f.read_text().replace("<path", "<path class='touched'", 1))
    code, msg = run("run", job)
    assert_one_line_error(code, msg, "frame-0002.svg")
    assert "touched" in f.read_text()


def test_stale_frames_of_a_longer_run_are_removed(hop):
    job = _job(hop)
    assert run("run", "-q", job)[0] == 0
    text = (hop / "source_frames.svg").read_text()
    (hop / "source_frames.svg").write_text(text[: text.rindex('<g inkscape:groupmode')] + "</svg>\n")
    assert run("run", "-q", job)[0] == 0
    names = sorted(os.listdir(hop / "out" / "frames"))
    assert names[-1] == "frame-0023.svg"


def test_interrupted_write_leaves_previous_files(hop, monkeypatch):
    job = _job(hop)
    assert run("run", "-q", job)[0] == 0
    before = snapshot(hop / "out")
    from svgretarget.io import svgout

    calls = {"n": 0}
    real = os.replace

    def flaky(src, dst):
        calls["n"] += 1
        if calls["n"] == 5:
            raise KeyboardInterrupt
        return real(src, dst)

    monkeypatch.setattr(svgout.os, "replace", flaky)
    with pytest.raises(KeyboardInterrupt):
        from svgretarget.config import load_job
        from svgretarget.pipeline import run as run_job

        run_job(load_job(job))
    after = snapshot(hop / "out")
    assert set(after) == set(before)  # no temporary files left behind
    for name, data in after.items():
        assert data == before[name]  # every file whole: the old or an identical new one


def test_bad_frame_stops_or_is_skipped(hop):
    text = (hop / "source_frames.svg").read_text()
    i = text.index('id="frame 05-body"')
    j = text.index(' d="', i) + 4
    k = text.index('"', j)
    (hop / "source_frames.svg").write_text(text[:j] + "M1,1 L1,1 Z" + text[k:])
    code, out = run("run", _job(hop))
    assert_one_line_error(code, out, "layer 'frame 05'", "single point")
    assert not (hop / "out").exists()
    res = runner.invoke(app, ["run", "--skip-bad-frames", _job(hop)])
    assert res.exit_code == 0
    assert "skipped frame 'frame 05'" in res.output and "wrote 23 frames" in res.output
    assert "(1 skipped)" in res.output
    assert not (hop / "out" / "frames" / "frame-0005.svg").exists()
    assert (hop / "out" / "frames" / "frame-0006.svg").exists()


def test_unwritable_output_is_a_clear_error(hop, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    code, out = run("capture", str(hop / "job.yaml"), "-o", str(blocker / "m.json"))
    assert_one_line_error(code, out, "m.json", "cannot write")
    assert blocker.read_text() == "x"
