"""What the commands say (issue 21): inspect on files with nothing drawable, the run's summary,
Ctrl-C, pairing keys by order, the key-count error, help and usage lines, and the command line's
coercion without pydantic."""

import json
import os
import re
import subprocess
import sys

import pytest
import typer
from typer.testing import CliRunner

from svgretarget import commandline
from svgretarget.cli import app
from svgretarget.io.svgread import read_drawing

runner = CliRunner()
SVG = '<svg xmlns="http://www.w3.org/2000/svg" width="100" height="100" viewBox="0 0 100 100">{}</svg>'
# Inkscape's flowed text (examples/flowsample.svg is a file of nothing else)
FLOW = ('<flowRoot id="flow1"><flowRegion><rect width="80" height="40"/></flowRegion>'
        '<flowPara>Flowed text</flowPara></flowRoot>')


def _lines(res):
    return res.output.strip().splitlines()


# -- inspect ----------------------------------------------------------------------------------------


def test_inspect_of_a_file_with_only_flowed_text_lists_it_and_writes_an_empty_drawing(tmp_path):
    f, out = tmp_path / "flow.svg", tmp_path / "read.svg"
    f.write_text(SVG.format(FLOW))
    res = runner.invoke(app, ["inspect", str(f), "-o", str(out)])
    assert res.exit_code == 0, res.output
    assert _lines(res)[1:3] == ["drawing 'flow': 0 parts", "  left out: 1 text (#flow1)"]
    assert "nothing drawable was read" in _lines(res)[-1]
    text = out.read_text()
    assert 'viewBox="0 0 100 100"' in text and "<path" not in text


def test_inspect_of_layers_with_nothing_drawable(tmp_path):
    f = tmp_path / "keys.svg"
    f.write_text('<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/'
                 'inkscape"><g inkscape:groupmode="layer" inkscape:label="a"><text id="t">x</text></g>'
                 '<g inkscape:groupmode="layer" inkscape:label="b"><rect width="1" height="1"/></g></svg>')
    res = runner.invoke(app, ["inspect", str(f)])
    assert res.exit_code == 0, res.output
    assert _lines(res)[1:3] == ["layer 'a': 0 parts", "  left out: 1 text (#t)"]
    assert "layer 'b': 1 part" in res.output and "nothing drawable" not in res.output


def test_inspect_says_the_fill_rule_once(tmp_path):
    f = tmp_path / "a.svg"
    f.write_text(SVG.format('<path id="p" d="M0,0 L10,0 L10,10 Z" style="fill:#f00;fill-rule:evenodd"/>'))
    res = runner.invoke(app, ["inspect", str(f)])
    assert _lines(res)[2] == "  'p': 1 subpath (closed), fill-rule evenodd; fill:#f00"


def test_shapes_with_neither_fill_nor_stroke_are_left_out_and_said(tmp_path):
    f = tmp_path / "a.svg"
    f.write_text(SVG.format('<path id="p" d="M0,0 L10,0 L10,10 Z"/>'
                            '<path id="inv" d="M0,0 L10,0 L10,10 Z" style="fill:none;stroke:none"/>'
                            '<rect id="r" width="5" height="5" fill="none"/>'
                            '<path id="line" d="M0,0 L10,10" fill="none" stroke="#000"/>'))
    d, _ = read_drawing(str(f))
    assert [p.label for p in d.parts] == ["p", "line"]
    res = runner.invoke(app, ["inspect", str(f)])
    assert "drawing 'a': 2 parts" in res.output
    assert "left out: 2 shapes with no fill or stroke (#inv, #r)" in res.output


def test_inspect_of_a_gif_says_it_is_not_an_svg(tmp_path):
    f = tmp_path / "clip.gif"
    f.write_bytes(b"GIF89a\x01\x00\x01\x00\x80\x00\x00\x00\x00\x00\xff\xff\xff!\xf9\x04\x01\x00\x00\x00\x00,"
                  b"\x00\x00\x00\x00\x01\x00\x01\x00\x00\x02\x02D\x01\x00;")
    res = runner.invoke(app, ["inspect", str(f)])
    assert res.exit_code == 1
    assert _lines(res) == [f"error: {f}: not an SVG file (a GIF image)"]


# -- run: the summary, Ctrl-C ---------------------------------------------------------------------


def _job(hop, output):
    path = hop / "j.yaml"
    path.write_text(json.dumps({"source": {"keys": "source_keys.svg", "frames": "source_frames.svg"},
                                "target": {"keys": "target_keys.svg"}, "output": output}))
    return str(path)


def test_run_without_frames_says_what_it_wrote(hop):
    res = runner.invoke(app, ["run", _job(hop, {"animation": "out/anim.svg", "motion": "out/m.json"})])
    assert res.exit_code == 0, res.output
    assert _lines(res) == [f"wrote {hop / 'out' / 'anim.svg'}, {hop / 'out' / 'm.json'}"]


def test_ctrl_c_while_writing_says_what_was_kept(hop, monkeypatch):
    import svgretarget.stages.write as write

    calls = []

    def stop_after_three(path, text, seal=False):
        if len(calls) == 3:
            raise KeyboardInterrupt
        calls.append(path)
        return real(path, text, seal)

    real = write.atomic_write
    monkeypatch.setattr(write, "atomic_write", stop_after_three)
    res = runner.invoke(app, ["run", _job(hop, {"frames": "out/frames"}), "--workers", "1"])
    assert res.exit_code == 130
    (line,) = _lines(res)
    assert line.startswith("interrupted while writing: kept the 3 files written (") and "temporary files removed" in line
    folder = hop / "out" / "frames"
    kept = json.loads((folder / ".svgretarget-manifest.json").read_text())
    assert sorted(os.listdir(folder)) == [".svgretarget-manifest.json", "frame-0001.svg", "frame-0002.svg",
                                          "frame-0003.svg"]
    assert "frame-0003.svg" in json.dumps(kept)


def test_ctrl_c_before_writing_says_nothing_was_written(hop, monkeypatch):
    import svgretarget.stages.load as load

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(load.svgread, "read_layers", interrupted)
    res = runner.invoke(app, ["run", _job(hop, {"frames": "out/frames"})])
    assert res.exit_code == 130
    assert _lines(res) == ["interrupted: nothing was written (files are written whole, through temporary files, "
                           "or not at all)"]
    assert not (hop / "out").exists()


def test_a_real_sigint_exits_130_with_one_line(hop):
    # SIGINT delivered to the process itself, while the job's keys are read
    code = ("import os, signal, sys\n"
            "import svgretarget.io.svgread as r\n"
            "real = r.read_layers\n"
            "def read(*a, **k):\n"
            "    os.kill(os.getpid(), signal.SIGINT)\n"
            "    return real(*a, **k)\n"
            "r.read_layers = read\n"
            f"sys.argv = ['svgretarget', 'run', {_job(hop, {'frames': 'out/frames'})!r}]\n"
            "from svgretarget.__main__ import main\n"
            "main()\n")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                         cwd=os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    assert res.returncode == 130, res.stderr
    assert res.stderr.strip().splitlines() == ["interrupted: nothing was written (files are written whole, "
                                               "through temporary files, or not at all)"]


# -- keys: pairing by order, the count ----------------------------------------------------------------


def _relabel(path, pairs):
    text = path.read_text()
    for old, new in pairs:
        text = text.replace(f'inkscape:label="{old}"', f'inkscape:label="{new}"')
    path.write_text(text)


def test_keys_paired_by_order_with_unalike_labels_warn_once(hop):
    _relabel(hop / "source_keys.svg", [("rest", "sit"), ("squash", "crouch"), ("stretch", "leap")])
    res = runner.invoke(app, ["run", "-q", _job(hop, {"frames": "out/frames"})])
    assert res.exit_code == 0, res.output
    (line,) = _lines(res)
    assert line.startswith("warning: key poses paired by order")
    assert "['sit', 'crouch', 'leap']" in line and "['rest', 'squash', 'stretch']" in line
    assert "source_keys.svg" in line and "target_keys.svg" in line


def test_keys_paired_by_label_do_not_warn(hop):
    res = runner.invoke(app, ["run", "-q", _job(hop, {"frames": "out/frames"})])
    assert res.exit_code == 0 and res.output == ""


def _drop_last_layer(path):
    text = path.read_text()
    path.write_text(text[:text.rfind('<g inkscape:groupmode="layer"')] + "</svg>\n")


def test_key_count_error_names_the_missing_pose(hop):
    _drop_last_layer(hop / "target_keys.svg")
    res = runner.invoke(app, ["run", _job(hop, {"frames": "out/frames"})])
    assert res.exit_code == 1
    (line,) = _lines(res)
    assert line.startswith("error: key count mismatch: ") and "has 3 key poses" in line and "has 2: " in line
    assert line.endswith(f"draw the target in the missing pose 'stretch' (source key 3), as a layer of "
                         f"{hop / 'target_keys.svg'}")


def test_key_count_error_names_the_extra_pose_and_the_frames_to_list(hop):
    job = hop / "j.yaml"
    job.write_text(json.dumps({"source": {"keys": {"frames": [1, 12]}, "frames": "source_frames.svg"},
                               "target": {"keys": "target_keys.svg"}, "output": {"frames": "out"}}))
    res = runner.invoke(app, ["run", str(job)])
    assert res.exit_code == 1
    (line,) = _lines(res)
    assert "source.keys.frames" in line and "has 2 key poses" in line
    assert line.endswith(f"remove the extra pose 'stretch' (layer 3) from {hop / 'target_keys.svg'}, or list 3 "
                         "frames in source.keys.frames")


# -- help and usage -------------------------------------------------------------------------------------


def _help(*command):
    res = runner.invoke(app, [*command, "--help"], env={"COLUMNS": "200"})
    assert res.exit_code == 0, res.output
    return res.output


@pytest.mark.parametrize("command", ["keys", "retarget"])
def test_frames_help_names_every_kind_of_input(command):
    text = _help(command)
    for kind in ("GIF", "video", "Lottie", "images"):
        assert kind in text, (command, kind)


@pytest.mark.parametrize("command, usage", [
    (["run"], "run [OPTIONS] JOB.yaml"),
    (["retarget"], "retarget [OPTIONS] SOURCE_KEYS TARGET_KEYS FRAMES"),
    (["capture"], "capture [OPTIONS] JOB.yaml | SOURCE_KEYS FRAMES"),
    (["batch"], "batch [OPTIONS] [JOB.yaml ...]"),
    (["inkscape", "effect"], "effect [OPTIONS] DOCUMENT.svg")])
def test_usage_lines_name_arguments_without_braces(command, usage):
    line = next(ln for ln in _help(*command).splitlines() if "Usage:" in ln)
    assert usage in line and "{" not in line, line


def _commands(cmd, path=()):
    yield path, cmd
    for name, sub in getattr(cmd, "commands", {}).items():
        yield from _commands(sub, path + (name,))


def test_option_help_is_short():
    from svgretarget import config
    from svgretarget.config import HELP_CHARS, describe
    from svgretarget.pipeline import StageRegistry

    reg = StageRegistry.installed()
    configs = [reg.get(n).Config for n in reg.names()] + [config.KeyFrames, config.SourceSpec, config.TargetSpec,
                                                           config.OutputSpec]
    long = [(cls.__name__, name, len(h)) for cls in configs for name, _, _, h in describe(cls) if len(h) > HELP_CHARS]
    for path, cmd in _commands(typer.main.get_command(app)):
        long += [(path, p.name, len(p.help)) for p in cmd.params if len(getattr(p, "help", None) or "") > HELP_CHARS]
    assert long == []


def test_the_job_reference_keeps_the_detail():
    from svgretarget.config import reference_markdown

    text = reference_markdown()
    assert "as `svgretarget keys` draws the guides" in text  # source.keys.align's detail
    assert "a near-symmetric body does not flip" in text  # the capture's track


# -- the coercion of values (typer 0.29 and later) ---------------------------------------------------------


def test_plain_coercion():
    p = commandline.Plain(int, False, low=0)
    assert p.coerce("3") == 3 and p.coerce(0) == 0 and p.coerce(None) is None
    with pytest.raises(typer.BadParameter, match=r"-1 is not in the range x>=0\."):
        p.coerce("-1")
    with pytest.raises(typer.BadParameter, match=r"'x' is not a valid integer\."):
        p.coerce("x")
    assert commandline.Plain(float, False).coerce("12.5") == 12.5
    assert commandline.Plain(str, True).coerce(("a", "b")) == ["a", "b"]
    assert commandline.Plain(str, True).coerce(None) == ()
    assert commandline.Plain(bool, False).coerce("false") is False
    with pytest.raises(typer.BadParameter, match="not in the range x>=1 and x<=2"):
        commandline.Plain(int, False, 1, 2).coerce("3")


def test_commands_import_no_pydantic(hop):
    # typer 0.29 imports pydantic for any value it coerces itself: 70 ms a command (docs/benchmarks.md)
    code = ("import sys\n"
            f"sys.argv = ['svgretarget', 'run', '-q', '--workers', '1', {_job(hop, {'frames': 'out'})!r}]\n"
            "from svgretarget.__main__ import main\n"
            "try:\n    main()\nexcept SystemExit as e:\n    assert not e.code, e.code\n"
            "print(sorted(m for m in sys.modules if m.split('.')[0] == 'pydantic'))\n")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300,
                         cwd=os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == "[]"
    assert re.search(r"frame-0024\.svg", " ".join(os.listdir(hop / "out")))
