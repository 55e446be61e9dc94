"""Targets with holes and more parts than the source, end to end through SVG files."""

import re

import numpy as np
import pytest
from typer.testing import CliRunner

from svgretarget.cli import app
from svgretarget.core.contour import signed_area
from svgretarget.io.svgread import read_drawing
from svgretarget.testing import bezier_path_data, layered_svg, redraw


@pytest.fixture
def glyph_job(tmp_path, hop_module):
    h = hop_module
    keys = ["rest", "squash", "stretch"]
    rings = []
    for body in h.TGT_BODY:
        c = body.mean()
        hole = redraw(c + 0.45 * (body - c), reverse=True)  # drawn the other way: a hole
        rings.append([("ring", bezier_path_data(body) + " " + bezier_path_data(hole)),
                      ("ear", bezier_path_data(c + 0.2 * (body - c) - 40j)),
                      ("whisker", f"M{c.real - 30:.3f},{c.imag + 10:.3f} C{c.real - 20:.3f},{c.imag + 5:.3f} "
                                  f"{c.real - 10:.3f},{c.imag + 5:.3f} {c.real:.3f},{c.imag + 12:.3f}")])
    (tmp_path / "tk.svg").write_text(layered_svg(list(zip(keys, rings)), styles=[
        "fill:#333;fill-rule:nonzero", "fill:#c33", "fill:none;stroke:#000;stroke-width:1.5"]))
    (tmp_path / "sk.svg").write_text(open(f"{h.HERE}/source_keys.svg").read())
    (tmp_path / "fr.svg").write_text(open(f"{h.HERE}/source_frames.svg").read())
    (tmp_path / "job.yaml").write_text("source: {keys: sk.svg, frames: fr.svg}\ntarget: {keys: tk.svg}\n"
                                       "output: {frames: out, animation: anim.svg}\n")
    res = CliRunner().invoke(app, ["run", "-q", str(tmp_path / "job.yaml")])
    assert res.exit_code == 0, res.output
    return tmp_path


def test_hole_stays_a_hole_and_parts_keep_style_and_order(glyph_job):
    for i in (1, 9, 20):
        text = (glyph_job / "out" / f"frame-{i:04d}.svg").read_text()
        ids = re.findall(r'<path [^>]*id="([^"]+)"', text)
        assert ids == ["ring", "ear", "whisker"]  # z-order kept
        d, _ = read_drawing(str(glyph_job / "out" / f"frame-{i:04d}.svg"))
        ring, ear, whisker = d.parts
        assert len(ring.contours) == 2
        outer, inner = ring.contours
        assert np.sign(signed_area(outer)) == -np.sign(signed_area(inner))
        assert abs(signed_area(inner)) < 0.5 * abs(signed_area(outer))
        assert dict(ring.style)["fill"] == "#333" and dict(ring.style)["fill-rule"] == "nonzero"
        assert dict(ear.style)["fill"] == "#c33"
        # the open whisker stays open: no Z, and its ends stay apart
        assert whisker.closed == (False,)
        assert re.search(r'd="M[^"Z]*"[^>]*id="whisker"', text)
        z = whisker.contours[0]
        assert abs(z[0] - z[-1]) > 20


def test_every_target_part_moves_with_the_source(glyph_job):
    def centre(i, part):
        d, _ = read_drawing(str(glyph_job / "out" / f"frame-{i:04d}.svg"))
        return d.parts[part].contours[0].mean()

    for part in range(3):
        path = [centre(i, part) for i in (1, 6, 12, 18, 24)]
        # the hop travels 240 units to the right over the sequence
        assert path[-1].real - path[0].real > 150
