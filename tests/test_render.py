"""Outputs rendered by the real programs: headless Chromium (animation timing) and Inkscape.

These need Debian's chromium and inkscape (``.ci/run`` installs them). Outside CI a missing
program skips its tests; in CI (``CI=true``) it fails them.
"""

import os
import shutil
import subprocess
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from typer.testing import CliRunner

from svgretarget.cli import app

INKSCAPE = shutil.which("inkscape")


@pytest.fixture(scope="module")
def outputs(tmp_path_factory, root):
    dst = tmp_path_factory.mktemp("render") / "hop"
    shutil.copytree(os.path.join(root, "examples", "hop"), dst, ignore=shutil.ignore_patterns("out"))
    job = dst / "job.yaml"
    job.write_text(job.read_text().replace("  animation: out/animation.svg",
                                           "  animation: out/animation.svg\n  layered: out/layered.svg"))
    res = CliRunner().invoke(app, ["run", "-q", str(job)])
    assert res.exit_code == 0, res.output
    return dst / "out"


@pytest.fixture
def inkscape(need):
    need("inkscape", INKSCAPE)
    return INKSCAPE


def shot(browser, pixels, url, time=None):
    page = browser.new_page(viewport={"width": 400, "height": 300})
    page.goto(url)
    if time is not None:
        page.evaluate(f"() => {{ const s = document.documentElement; s.pauseAnimations(); s.setCurrentTime({time}); }}")
        page.wait_for_timeout(50)
    png = page.screenshot()
    page.close()
    return pixels(png)


def test_animation_times_match_frame_files_in_chromium(browser, pixels, outputs):
    fps = 12.0
    a, b = 3, 15  # two frames far apart in the hop
    at_a = shot(browser, pixels, (outputs / "animation.svg").as_uri(), (a - 0.5) / fps)
    at_b = shot(browser, pixels, (outputs / "animation.svg").as_uri(), (b - 0.5) / fps)
    frame_a = shot(browser, pixels, (outputs / "frames" / f"frame-{a:04d}.svg").as_uri())
    frame_b = shot(browser, pixels, (outputs / "frames" / f"frame-{b:04d}.svg").as_uri())
    assert np.mean(np.abs(at_a - at_b)) > 1.0  # two different pictures
    assert np.mean(np.abs(at_a - frame_a)) < 0.05 and np.mean(np.abs(at_b - frame_b)) < 0.05
    assert np.mean(np.abs(at_a - frame_b)) > 1.0


def inkscape_png(pixels, src, dst):
    subprocess.run([INKSCAPE, str(src), "--export-type=png", f"--export-filename={dst}",
                    "--export-background=white", "--export-background-opacity=1"],
                   check=True, capture_output=True, timeout=120)
    with open(dst, "rb") as fh:
        return pixels(fh.read())


@pytest.mark.parametrize("name", ["frames/frame-0001.svg", "frames/frame-0012.svg", "animation.svg", "layered.svg"])
def test_every_output_kind_renders_in_inkscape(inkscape, pixels, outputs, tmp_path, name):
    img = inkscape_png(pixels, outputs / name, tmp_path / "x.png")
    assert img.shape == (300, 400)
    drawn = img < 250
    assert 500 < drawn.sum() < 0.5 * drawn.size  # the character, not an empty or black page


def test_layered_file_shows_first_layer_and_keeps_labels_in_inkscape(inkscape, pixels, outputs, tmp_path):
    layered = inkscape_png(pixels, outputs / "layered.svg", tmp_path / "l.png")
    first = inkscape_png(pixels, outputs / "frames" / "frame-0001.svg", tmp_path / "f.png")
    assert np.mean(np.abs(layered - first)) < 0.5
    # Inkscape reads the layers and writes them back with their labels
    saved = tmp_path / "saved.svg"
    subprocess.run([INKSCAPE, str(outputs / "layered.svg"), "--export-type=svg",
                    f"--export-filename={saved}"], check=True, capture_output=True, timeout=120)
    ns = {"svg": "http://www.w3.org/2000/svg", "ink": "http://www.inkscape.org/namespaces/inkscape"}
    layers = [g for g in ET.parse(saved).getroot().findall("svg:g", ns)
              if g.get(f"{{{ns['ink']}}}groupmode") == "layer"]
    assert [g.get(f"{{{ns['ink']}}}label") for g in layers] == [f"frame {i:02d}" for i in range(1, 25)]


def test_layered_file_shows_its_first_layer_in_chromium(browser, pixels, outputs):
    layered = shot(browser, pixels, (outputs / "layered.svg").as_uri())
    first = shot(browser, pixels, (outputs / "frames" / "frame-0001.svg").as_uri())
    later = shot(browser, pixels, (outputs / "frames" / "frame-0015.svg").as_uri())
    assert np.mean(np.abs(layered - first)) < 0.05
    assert np.mean(np.abs(layered - later)) > 1.0
