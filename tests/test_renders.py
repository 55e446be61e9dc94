"""Review renders: output.png and output.video (resvg), side by side, validation without the extra."""

import io

import numpy as np
import pytest
from typer.testing import CliRunner

from svgretarget.cli import app
from svgretarget.config import parse_job
from svgretarget.errors import ConfigError

pytest.importorskip("resvg_py")
imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")
from PIL import Image  # noqa: E402


def job_with(hop, lines):
    job = hop / "job.yaml"
    job.write_text(job.read_text().replace("  fps: 12\n", "  fps: 12\n" + "".join(f"  {x}\n" for x in lines)))
    res = CliRunner().invoke(app, ["run", str(job)])
    assert res.exit_code == 0, res.output
    return hop / "out", res.output


def fill_mask(path, shape):
    """The frame file's filled outlines rasterised independently: even-odd point in polygon at
    pixel centres, one user unit a pixel."""
    from svgretarget.io.svgread import read_drawing

    d, _ = read_drawing(str(path))
    h, w = shape
    y, x = np.mgrid[0:h, 0:w] + 0.5
    mask = np.zeros(shape, bool)
    for part in d.parts:
        for z in part.contours:
            a, b = z, np.roll(z, -1)
            inside = np.zeros(shape, bool)
            for p, q in zip(a, b):
                if p.imag == q.imag:
                    continue
                cross = ((p.imag > y) != (q.imag > y)) & (x < p.real + (y - p.imag) * (q.real - p.real) / (q.imag - p.imag))
                inside ^= cross
            mask |= inside
    return mask


def test_png_frames_match_a_rasterisation_of_the_frame_files(hop):
    out, text = job_with(hop, ["png: out/png"])
    assert "24 PNG frames" in text
    for n in (1, 12, 24):
        img = np.asarray(Image.open(out / "png" / f"frame-{n:04d}.png").convert("RGB"))
        assert img.shape == (300, 400, 3)
        drawn = img.min(axis=2) < 250  # fill (light grey) and stroke on white
        truth = fill_mask(out / "frames" / f"frame-{n:04d}.svg", img.shape[:2])
        iou = (drawn & truth).sum() / (drawn | truth).sum()
        assert iou > 0.9, iou


def test_png_bytes_are_the_same_each_run_and_in_the_manifest(hop):
    out, _ = job_with(hop, ["png: out/png"])
    first = (out / "png" / "frame-0005.png").read_bytes()
    res = CliRunner().invoke(app, ["run", str(hop / "job.yaml")])
    assert res.exit_code == 0, res.output
    assert (out / "png" / "frame-0005.png").read_bytes() == first
    import json

    listed = json.loads((out / "png" / ".svgretarget-manifest.json").read_text())["files"]
    assert len(listed) == 24 and "frame-0024.png" in listed


def test_side_by_side_is_source_then_result(hop):
    out, _ = job_with(hop, ["png: out/png", "side_by_side: true"])
    img = np.asarray(Image.open(out / "png" / "frame-0010.png").convert("RGB"))
    assert img.shape == (300, 800, 3)
    alone = np.asarray(Image.open(io.BytesIO(_render(out / "frames" / "frame-0010.svg"))).convert("RGB"))
    assert np.array_equal(img[:, 400:], alone)
    assert (img[:, :400].min(axis=2) < 200).sum() > 500  # the source is drawn on the left


def _render(path):
    import resvg_py

    return bytes(resvg_py.svg_to_bytes(svg_string=path.read_text(), background="#ffffff", skip_system_fonts=True))


@pytest.mark.parametrize("name", ["result.mp4", "result.webm", "result.gif"])
def test_video_decodes_to_every_frame(hop, name):
    out, _ = job_with(hop, [f"video: out/{name}", "side_by_side: true"])
    path = out / name
    if name.endswith(".gif"):
        with Image.open(path) as im:
            assert im.n_frames == 24 and im.size == (800, 300)
    else:
        reader = imageio_ffmpeg.read_frames(str(path))
        meta = next(reader)
        assert tuple(meta["size"]) == (800, 300)
        assert sum(1 for _ in reader) == 24
    first = path.read_bytes()
    res = CliRunner().invoke(app, ["run", str(hop / "job.yaml")])
    assert res.exit_code == 0
    assert path.read_bytes() == first  # same bytes again (same machine and ffmpeg)


def test_video_refuses_a_foreign_file(hop):
    (hop / "out").mkdir()
    (hop / "out" / "result.mp4").write_bytes(b"mine")
    job = hop / "job.yaml"
    job.write_text(job.read_text().replace("  fps: 12\n", "  fps: 12\n  video: out/result.mp4\n"))
    res = CliRunner().invoke(app, ["run", str(job)])
    assert res.exit_code == 1 and "will not overwrite" in res.output
    assert (hop / "out" / "result.mp4").read_bytes() == b"mine"


def test_without_the_render_extra_validation_names_the_key(monkeypatch, hop):
    from svgretarget.io import render

    monkeypatch.setattr(render, "_have", lambda name: False)
    data = {"source": {"keys": "a.svg", "frames": "b.svg"}, "target": {"keys": "c.svg"},
            "output": {"video": "out/x.mp4", "png": "out/png"}}
    with pytest.raises(ConfigError) as err:
        parse_job(data, str(hop))
    lines = err.value.problems
    assert any(line.startswith("output.video:") and "pip install 'svgretarget[render]'" in line for line in lines)
    assert any(line.startswith("output.png:") and "pip install 'svgretarget[render]'" in line for line in lines)


def test_bad_video_suffix_is_a_config_error(hop):
    data = {"source": {"keys": "a.svg", "frames": "b.svg"}, "target": {"keys": "c.svg"},
            "output": {"video": "out/x.avi"}}
    with pytest.raises(ConfigError, match="output.video: x.avi: expected a .mp4, .webm or .gif"):
        parse_job(data, str(hop))
