"""Lottie as a source (issue 14): ``source.frames: anim.json`` is the animation drawn at each
frame by the lottie package's SVG exporter, then read as SVG frames."""

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from svgretarget.cli import app

pytest.importorskip("lottie")
runner = CliRunner()


def _capture(args, out):
    res = runner.invoke(app, ["capture", *args, "-o", str(out), "-q"])
    assert res.exit_code == 0, res.output
    return json.loads(out.read_text())


def test_capture_from_a_lottie_file_is_the_capture_from_its_svg_frames(hop, tmp_path):
    # a Lottie animation and its SVG frames, both written by one run (the bean onto itself)
    res = runner.invoke(app, ["retarget", str(hop / "source_keys.svg"), str(hop / "source_keys.svg"),
                              str(hop / "source_frames.svg"), "-o", str(tmp_path / "frames"),
                              "--lottie", str(tmp_path / "anim.json"), "-q"])
    assert res.exit_code == 0, res.output
    keys = str(hop / "source_keys.svg")
    a = _capture([keys, str(tmp_path / "anim.json")], tmp_path / "from_lottie.json")
    b = _capture([keys, str(tmp_path / "frames")], tmp_path / "from_svg.json")
    assert len(a["frames"]) == len(b["frames"]) == 24
    for field in ("weights", "scale", "translation"):
        x = np.array([f[field] for f in a["frames"]])
        y = np.array([f[field] for f in b["frames"]])
        assert np.abs(x - y).max() < 1e-6, field


def test_a_job_reads_lottie_frames(hop, tmp_path):
    res = runner.invoke(app, ["retarget", str(hop / "source_keys.svg"), str(hop / "source_keys.svg"),
                              str(hop / "source_frames.svg"), "-o", str(tmp_path / "f"),
                              "--lottie", str(hop / "anim.json"), "-q"])
    assert res.exit_code == 0, res.output
    (hop / "job2.yaml").write_text((hop / "job.yaml").read_text().replace("frames: source_frames.svg",
                                                                          "frames: anim.json"))
    res = runner.invoke(app, ["run", str(hop / "job2.yaml")])
    assert res.exit_code == 0, res.output
    assert len(list((hop / "out" / "frames").glob("frame-*.svg"))) == 24


def test_a_broken_lottie_file_is_one_readable_error(hop, tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"not": "lottie"')
    res = runner.invoke(app, ["capture", str(hop / "source_keys.svg"), str(bad), "-o", str(tmp_path / "m.json")])
    assert res.exit_code == 1
    assert "bad.json: not a Lottie animation" in res.output and "Traceback" not in res.output
