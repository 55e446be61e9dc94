"""The HTML preview in headless Chromium: loads cleanly, the slider drives both animations."""

import os
import re
import shutil

import pytest
from typer.testing import CliRunner

from svgretarget.cli import app



@pytest.fixture(scope="module")
def page_file(tmp_path_factory, root):
    dst = tmp_path_factory.mktemp("preview") / "frog_rabbit"
    shutil.copytree(os.path.join(root, "examples", "frog_rabbit"), dst, ignore=shutil.ignore_patterns("out"))
    res = CliRunner().invoke(app, ["preview", str(dst / "job.yaml"), "-o", str(dst / "preview.html")])
    assert res.exit_code == 0, res.output
    return dst / "preview.html"


def test_preview_is_self_contained(page_file):
    text = page_file.read_text()
    assert not re.search(r"""(src|href)\s*=\s*["'](?:https?:)?//""", text)
    assert "@import" not in text and "url(" not in text
    assert text.count('<g id="src-') == 30 and text.count('<g id="out-') == 30


def test_preview_slider_moves_both_animations(browser, pixels, page_file):
    page = browser.new_page(viewport={"width": 1000, "height": 900})
    errors = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(page_file.as_uri())
    assert page.evaluate("document.body.dataset.frame") == "1"
    slider = page.locator("#slider")
    slider.fill("17")  # sets the value and fires input, as a user dragging it
    visible = page.evaluate("""() => ['src', 'out'].map(side =>
        Array.from(document.querySelectorAll('g[id^=' + side + '-]'))
             .filter(g => g.getAttribute('display') !== 'none').map(g => g.id))""")
    assert visible == [["src-17"], ["out-17"]]
    assert "frame 17 / 30" in page.locator("#label").inner_text()
    png = pixels(page.screenshot())
    page.close()
    assert errors == []
    # both characters drawn: ink in the left (source) and right (retargeted) panels
    left, right = png[80:400, 20:450], png[80:400, 475:905]
    assert (left < 200).sum() > 500 and (right < 200).sum() > 500


def test_preview_play_advances(browser, page_file):
    page = browser.new_page()
    page.goto(page_file.as_uri())
    page.click("#play")
    page.wait_for_timeout(400)
    page.click("#play")
    frame = int(page.evaluate("document.body.dataset.frame"))
    page.close()
    assert frame > 1


def test_preview_plots_the_fitted_rotation_per_frame(page_file):
    # one point per frame, in the plot's own scale: a flip would show as a jump of the line
    text = page_file.read_text()
    plot = re.search(r'class="rot">.*?<polyline points="([^"]+)"', text).group(1)
    pts = [tuple(map(float, p.split(","))) for p in plot.split()]
    assert [x for x, _ in pts] == list(range(1, 31))
    title = re.search(r"fitted rotation per frame \((-?\d+) to (-?\d+) deg", text)
    lo, hi = int(title.group(1)), int(title.group(2))
    assert lo <= -10 and hi >= 10 and all(10 <= y <= 100 for _, y in pts)
    # the frog turns a little while it hops: no frame is drawn near the top or bottom of a +-10 deg plot
    assert (lo, hi) == (-10, 10)
