import os
import shutil

import numpy as np
import pytest
from typer.testing import CliRunner

from svgretarget.cli import app
from svgretarget.io.svgread import read_drawing, read_layers
from svgretarget.testing import scenario_error

runner = CliRunner()



def _outline_sets(folder, count):
    out = []
    for i in range(count):
        d, _ = read_drawing(str(folder / f"frame-{i + 1:04d}.svg"))
        out.append([c for p in d.parts for c in p.contours])
    return out


def test_run_shipped_example_matches_ground_truth(hop, hop_module):
    res = runner.invoke(app, ["run", str(hop / "job.yaml")])
    assert res.exit_code == 0, res.output
    assert "wrote 24 frames" in res.output
    frames = hop / "out" / "frames"
    assert sorted(os.listdir(frames)) == [".svgretarget-manifest.json"] + [f"frame-{i:04d}.svg" for i in range(1, 25)]
    got = _outline_sets(frames, 24)
    err = scenario_error(got, hop_module.truth())
    assert err.mean() < 0.2 and err.max() < 0.5
    # page copied from the source frames; styles from the target
    text = (frames / "frame-0001.svg").read_text()
    assert 'viewBox="0 0 400 300"' in text and 'width="400"' in text
    assert 'fill="#222222"' in text and 'id="eye"' in text
    anim = (hop / "out" / "animation.svg").read_text()
    assert anim.count("<animate ") == 2 and 'repeatCount="indefinite"' in anim
    assert 'dur="2s"' in anim  # 24 frames at 12 fps


@pytest.mark.same_bytes
def test_same_job_same_bytes(hop):
    assert runner.invoke(app, ["run", "-q", str(hop / "job.yaml")]).exit_code == 0
    first = {p: (hop / "out" / "frames" / p).read_bytes() for p in os.listdir(hop / "out" / "frames")}
    anim = (hop / "out" / "animation.svg").read_bytes()
    shutil.rmtree(hop / "out")
    res = runner.invoke(app, ["run", "-q", str(hop / "job.yaml")])
    assert res.exit_code == 0 and res.output == ""
    assert first == {p: (hop / "out" / "frames" / p).read_bytes() for p in first}
    assert anim == (hop / "out" / "animation.svg").read_bytes()


def test_animation_keyframes_share_command_structure(hop):
    import re

    runner.invoke(app, ["run", "-q", str(hop / "job.yaml")])
    anim = (hop / "out" / "animation.svg").read_text()
    for values in re.findall(r'values="([^"]*)"', anim):
        frames = values.split(";")
        assert len(frames) == 24
        shapes = {re.sub(r"[-0-9.]+", "n", f) for f in frames}
        assert len(shapes) == 1


def test_retarget_command_with_folder_of_frames(hop, tmp_path):
    # split the layered frames file into a folder of single-frame files
    doc = read_layers(str(hop / "source_frames.svg"))
    folder = tmp_path / "frames_in"
    folder.mkdir()
    src_text = (hop / "source_frames.svg").read_text()
    import re

    for i, layer in enumerate(re.findall(r"<g inkscape:groupmode.*?</g>", src_text, re.S)):
        (folder / f"f{i:03d}.svg").write_text(
            '<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" '
            'width="400" height="300" viewBox="0 0 400 300">' + layer.replace('style="display:none"', "") + "</svg>")
    assert len(os.listdir(folder)) == len(doc.layers)
    out = tmp_path / "o"
    res = runner.invoke(app, ["retarget", str(hop / "source_keys.svg"), str(hop / "target_keys.svg"),
                              str(folder), "-o", str(out), "--animation", str(out / "a.svg"),
                              "--layered", str(out / "l.svg"), "--motion", str(out / "m.json")])
    assert res.exit_code == 0, res.output
    assert (out / "l.svg").exists() and '"format": "svgretarget-motion"' in (out / "m.json").read_text()
    assert len([f for f in os.listdir(out) if f.startswith("frame-")]) == 24
    # the same frames as the layered job
    assert runner.invoke(app, ["run", "-q", str(hop / "job.yaml")]).exit_code == 0
    a = _outline_sets(out, 24)
    b = _outline_sets(hop / "out" / "frames", 24)
    assert np.max(scenario_error(a, b)) < 0.05


def test_validate_and_stages(hop):
    res = runner.invoke(app, ["validate", str(hop / "job.yaml")])
    assert res.exit_code == 0 and "ok (7 stages" in res.output
    res = runner.invoke(app, ["stages"])
    assert res.exit_code == 0
    assert "multiscale  [svgretarget" in res.output and "J: an integer or null >= 1 = None" in res.output


def test_errors_are_one_line_with_exit_1(hop):
    (hop / "bad.yaml").write_text("source: {keys: source_keys.svg, frames: source_frames.svg}\n"
                                  "target: {keys: missing.svg}\noutput: {frames: out/f}\n")
    res = runner.invoke(app, ["run", str(hop / "bad.yaml")])
    assert res.exit_code == 1
    assert res.output.startswith("error: ") and "missing.svg: no such file" in res.output
    assert "Traceback" not in res.output
    (hop / "bad2.yaml").write_text("source: {keys: a.svg, frames: b.svg}\ntarget: {keys: c.svg}\n"
                                   "output: {frames: o}\npipeline: [load, {use: multiscale, with: {J: two}}]\n")
    res = runner.invoke(app, ["validate", str(hop / "bad2.yaml")])
    assert res.exit_code == 1
    assert "pipeline[1].with.J: expected an integer or null >= 1, got 'two'" in res.output


def test_usage_error_exit_2():
    res = runner.invoke(app, ["run"])
    assert res.exit_code == 2


def test_key_count_mismatch(hop, tmp_path):
    text = (hop / "target_keys.svg").read_text()
    cut = text[: text.rindex('<g inkscape:groupmode')] + "</svg>\n"
    (hop / "target_keys.svg").write_text(cut)
    res = runner.invoke(app, ["run", str(hop / "job.yaml")])
    assert res.exit_code == 1
    assert "key count mismatch" in res.output and "source_keys.svg has 3" in res.output
    assert "target_keys.svg has 2" in res.output


@pytest.mark.same_bytes
def test_capture_then_apply_gives_the_same_bytes_as_run(hop, tmp_path):
    assert runner.invoke(app, ["run", "-q", str(hop / "job.yaml")]).exit_code == 0
    res = runner.invoke(app, ["capture", str(hop / "job.yaml"), "-o", str(tmp_path / "m.json")])
    assert res.exit_code == 0 and "captured 24 frames" in res.output
    out = tmp_path / "applied"
    res = runner.invoke(app, ["apply", str(tmp_path / "m.json"), str(hop / "target_keys.svg"), "-o", str(out),
                              "--animation", str(out / "animation.svg"), "--precision", "2"])
    assert res.exit_code == 0, res.output
    for i in range(1, 25):
        name = f"frame-{i:04d}.svg"
        assert (out / name).read_bytes() == (hop / "out" / "frames" / name).read_bytes()
    assert (out / "animation.svg").read_bytes() == (hop / "out" / "animation.svg").read_bytes()
    # capture from the two files gives the same motion as the job
    res = runner.invoke(app, ["capture", str(hop / "source_keys.svg"), str(hop / "source_frames.svg"),
                              "-o", str(tmp_path / "m2.json")])
    assert res.exit_code == 0
    assert (tmp_path / "m2.json").read_text().split('"samples"')[1] == (tmp_path / "m.json").read_text().split('"samples"')[1]


def test_metadata_traces_version_and_inputs(hop):
    import re

    from svgretarget import __version__

    assert runner.invoke(app, ["run", "-q", str(hop / "job.yaml")]).exit_code == 0
    from svgretarget.io.provenance import read_metadata

    text = (hop / "out" / "frames" / "frame-0001.svg").read_text()
    # RDF with Dublin Core in <metadata>, read back by the project itself
    meta = re.search(r'<metadata><rdf:RDF [^>]*><rdf:Description rdf:about="" dc:creator="svgretarget ([^"]+)" '
                     r'dc:source="(sha256:[0-9a-f]{64})" /></rdf:RDF></metadata>', text)
    assert meta and meta.group(1) == __version__
    assert read_metadata(text) == {"version": __version__, "job": meta.group(2)}
    assert meta.group(2) in (hop / "out" / "animation.svg").read_text()
    # another input, another digest
    keys = hop / "target_keys.svg"
    keys.write_text(keys.read_text().replace("fill:#222222", "fill:#222223"))
    assert runner.invoke(app, ["run", "-q", "--force", str(hop / "job.yaml")]).exit_code == 0
    text2 = (hop / "out" / "frames" / "frame-0001.svg").read_text()
    assert meta.group(2) not in text2


def test_layered_output_has_a_layer_per_frame(hop):
    import xml.etree.ElementTree as ET

    job = hop / "job.yaml"
    job.write_text(job.read_text().replace("  fps: 12", "  fps: 12\n  layered: out/layered.svg"))
    assert runner.invoke(app, ["run", "-q", str(job)]).exit_code == 0
    ink = "{http://www.inkscape.org/namespaces/inkscape}"
    root = ET.parse(hop / "out" / "layered.svg").getroot()
    layers = [g for g in root if g.get(f"{ink}groupmode") == "layer"]
    assert [g.get(f"{ink}label") for g in layers] == [f"frame {i:02d}" for i in range(1, 25)]
    assert layers[0].get("style") is None and all(g.get("style") == "display:none" for g in layers[1:])
    paths = layers[2].findall("{http://www.w3.org/2000/svg}path")
    assert [p.get(f"{ink}label") for p in paths] == ["body", "eye"] and paths[0].get("id") == "body-0003"
    # read back as frames, it is the sequence itself
    doc = read_layers(str(hop / "out" / "layered.svg"))
    assert len(doc.layers) == 24 and len(doc.layers[3].parts) == 2


def test_apply_checks_key_count(hop, tmp_path):
    assert runner.invoke(app, ["capture", str(hop / "job.yaml"), "-o", str(tmp_path / "m.json")]).exit_code == 0
    text = (hop / "target_keys.svg").read_text()
    (hop / "t2.svg").write_text(text[: text.rindex('<g inkscape:groupmode')] + "</svg>\n")
    res = runner.invoke(app, ["apply", str(tmp_path / "m.json"), str(hop / "t2.svg"), "-o", str(tmp_path / "o")])
    assert res.exit_code == 1 and "key count mismatch" in res.output and "3 key poses" in res.output


@pytest.mark.same_bytes
def test_workers_give_the_same_bytes(hop, tmp_path):
    # enough frames for several chunks: the hop frames four times over
    text = (hop / "source_frames.svg").read_text()
    head, rest = text.split("\n", 2)[0:2], text.split("\n", 2)[2]
    layers = rest[: rest.rindex("</svg>")]
    (hop / "many.svg").write_text("\n".join(head) + "\n" + layers * 12 + "</svg>\n")
    for w in ("1", "2"):
        (hop / f"j{w}.yaml").write_text("source: {keys: source_keys.svg, frames: many.svg}\n"
                                        f"target: {{keys: target_keys.svg}}\noutput: {{frames: out{w}, animation: a{w}.svg}}\n")
        res = runner.invoke(app, ["run", "-q", "--workers", w, str(hop / f"j{w}.yaml")])
        assert res.exit_code == 0, res.output
    names = sorted(os.listdir(hop / "out1"))
    assert len(names) == 24 * 12 + 1
    for n in names:
        if n.startswith("frame-"):
            assert (hop / "out1" / n).read_bytes() == (hop / "out2" / n).read_bytes()
    a1, a2 = (hop / "a1.svg").read_text(), (hop / "a2.svg").read_text()
    assert a1 == a2


def test_debug_shows_the_traceback(hop):
    from svgretarget.errors import InputError

    (hop / "bad.yaml").write_text("source: {keys: nope.svg, frames: source_frames.svg}\n"
                                  "target: {keys: target_keys.svg}\noutput: {frames: out}\n")
    res = runner.invoke(app, ["--debug", "run", str(hop / "bad.yaml")])
    assert res.exit_code != 0 and isinstance(res.exception, InputError)


def test_python_dash_m(hop):
    import subprocess
    import sys

    # run outside the repository, so that the installed package is imported, not the source tree
    res = subprocess.run([sys.executable, "-m", "svgretarget", "validate", str(hop / "job.yaml")],
                         capture_output=True, text=True, cwd=hop)
    assert res.returncode == 0 and "ok (7 stages" in res.stdout


def test_what_was_left_out_is_said_per_file(hop):
    """Issue 12: one line per input file names what was left out and where; -q silences it."""
    import re

    keys = hop / "source_keys.svg"
    text = keys.read_text()
    first = re.search(r'<g inkscape:groupmode="layer"[^>]*>', text).end()
    keys.write_text(text[:first] + '<text id="title">walk</text><g clip-path="url(#clip1)"/>'
                    '<g clip-path="url(#clip7)"/>' + text[first:])
    res = runner.invoke(app, ["run", str(hop / "job.yaml")])
    assert res.exit_code == 0, res.output
    lines = [x for x in res.output.splitlines() if "left out" in x]
    assert lines == [f"{keys}: left out: 1 text (#title), 2 clip-paths (#clip1, #clip7)"]
    res = runner.invoke(app, ["run", "-q", "--force", str(hop / "job.yaml")])
    assert res.exit_code == 0 and "left out" not in res.output


def test_inspect_lists_what_is_read_and_writes_it_as_plain_svg(tmp_path):
    f = tmp_path / "icon.svg"
    f.write_text('<svg xmlns="http://www.w3.org/2000/svg" width="100" height="50" viewBox="0 0 200 100">'
                 '<style>.a { fill: red }</style><rect class="a" id="r" x="1" y="2" width="10" height="10"/>'
                 '<path d="M0,0 L10,0 L10,10 Z M2,2 L3,3" fill-rule="evenodd"/><text id="t">x</text></svg>')
    out = tmp_path / "read.svg"
    res = runner.invoke(app, ["inspect", str(f), "-o", str(out)])
    assert res.exit_code == 0, res.output
    assert res.output.splitlines() == [
        f"{f}: 1 drawing (page width=100 height=50 viewBox=0 0 200 100)",
        "drawing 'icon': 2 parts",
        "  'r': 1 subpath (closed), fill-rule nonzero; fill:red",
        "  'part-2': 2 subpaths (closed, open), fill-rule evenodd; no other style",
        "  left out: 1 text (#t)"]
    again, page = read_drawing(str(out))
    assert (page.width, page.height, page.viewbox) == ("100", "50", "0 0 200 100")
    assert [dict(p.style)["fill-rule"] for p in again.parts] == ["nonzero", "evenodd"]
    first = again.parts[0].contours[0]
    assert np.allclose((first.real.min(), first.imag.min(), first.real.max(), first.imag.max()), (1, 2, 11, 12))
    res = runner.invoke(app, ["inspect", str(tmp_path / "none.svg")])
    assert res.exit_code == 1 and "none.svg: no such file" in res.output
