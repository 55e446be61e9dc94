"""The Lottie output (``output.lottie``): read back by the ``lottie`` package's importer, and
drawn by a real player, lottie-web 5.x in Debian's headless Chromium, against the frame files
drawn by the same browser.

lottie-web comes from npm into ``tests/.cache/`` (not committed) the first time; without npm or
the network the player tests are skipped, and fail in CI (``CI=true``), where .ci/run has npm.
"""

import json
import os
import shutil
import subprocess

import numpy as np
import pytest
from typer.testing import CliRunner

from svgretarget.cli import app
from svgretarget.io.pathdata import parse

runner = CliRunner()
CACHE = os.path.join(os.path.dirname(os.path.abspath(__file__)), ".cache", "lottie-web")
PLAYER = os.path.join(CACHE, "node_modules", "lottie-web", "build", "player", "lottie.min.js")


def _with_lottie(job, extra="", write=None):
    text = job.read_text().replace("  animation: out/animation.svg", "  animation: out/animation.svg\n"
                                   "  lottie: out/anim.json" + extra)
    if write:
        text = text.replace("    with: {precision: 2}", "    with: {precision: 2, " + write + "}")
    job.write_text(text)
    return job


@pytest.fixture
def hop_lottie(hop):
    job = _with_lottie(hop / "job.yaml")
    res = runner.invoke(app, ["run", "-q", str(job)])
    assert res.exit_code == 0, res.output
    return hop / "out"


def _frame_segments(path, part):
    """The cubic segments ``(p0, p1, p2, p3)`` of each subpath of a frame file's part."""
    import re

    text = open(path, encoding="utf-8").read()
    d = re.findall(r'<path d="([^"]+)"[^>]*id="([^"]+)"', text)
    d = dict((i, v) for v, i in d)[part]
    return [[pts for kind, pts in segs] for segs, _closed in parse(d)]


def _lottie_segments(bezier):
    """The same from a lottie package Bezier: vertices and tangents relative to them."""
    v = [complex(p[0], p[1]) for p in bezier.vertices]
    i = [complex(p[0], p[1]) for p in bezier.in_tangents]
    o = [complex(p[0], p[1]) for p in bezier.out_tangents]
    n = len(v) if bezier.closed else len(v) - 1
    return [(v[k], v[k] + o[k], v[(k + 1) % len(v)] + i[(k + 1) % len(v)], v[(k + 1) % len(v)]) for k in range(n)]


def test_lottie_loads_with_the_lottie_importer_and_draws_the_frame_files_curves(hop_lottie):
    from lottie.importers.core import import_lottie
    from lottie.objects import Fill, Path, ShapeLayer, Stroke

    anim = import_lottie(str(hop_lottie / "anim.json"))
    assert (anim.frame_rate, anim.in_point, anim.out_point, anim.width, anim.height) == (12, 0, 24, 400, 300)
    # one shape layer per part, the SVG's last part on top
    assert [type(la) for la in anim.layers] == [ShapeLayer, ShapeLayer]
    assert [la.name for la in anim.layers] == ["eye", "body"]
    eye, body = anim.layers
    assert [type(s) for s in body.shapes] == [Path, Stroke, Fill]
    assert [type(s) for s in eye.shapes] == [Path, Fill]
    assert list(body.shapes[2].color.value) == pytest.approx([0xf2 / 255] * 3 + [1], abs=1e-4)
    assert body.shapes[1].width.value == 2
    for layer in anim.layers:
        kfs = layer.shapes[0].shape.keyframes
        assert [k.time for k in kfs] == list(range(24)) and all(k.hold for k in kfs)
        # the same command structure at every keyframe
        assert len({len(k.value.vertices) for k in kfs}) == 1
        for f in (0, 11, 23):
            want = _frame_segments(hop_lottie / "frames" / f"frame-{f + 1:04d}.svg", layer.name)
            assert len(want) == 1
            got = _lottie_segments(kfs[f].value)
            assert np.allclose(np.array(got), np.array(want[0]), atol=1e-9)


@pytest.mark.same_bytes
def test_same_job_same_lottie_bytes_and_the_manifest_protects_it(hop):
    job = _with_lottie(hop / "job.yaml")
    assert runner.invoke(app, ["run", "-q", str(job)]).exit_code == 0
    data = (hop / "out" / "anim.json").read_bytes()
    manifest = json.loads((hop / "out" / ".svgretarget-manifest.json").read_text())
    assert "anim.json" in manifest["files"]
    assert runner.invoke(app, ["run", "-q", str(job)]).exit_code == 0  # ours: replaced
    assert (hop / "out" / "anim.json").read_bytes() == data
    shutil.rmtree(hop / "out")
    assert runner.invoke(app, ["run", "-q", str(job)]).exit_code == 0
    assert (hop / "out" / "anim.json").read_bytes() == data
    assert not [n for n in os.listdir(hop / "out") if "tmp" in n]
    # changed by hand: refused, nothing written; --force overwrites
    (hop / "out" / "anim.json").write_text("{}")
    res = runner.invoke(app, ["run", "-q", str(job)])
    assert res.exit_code == 1 and "will not overwrite" in res.output and "anim.json" in res.output
    assert (hop / "out" / "anim.json").read_text() == "{}"
    assert runner.invoke(app, ["run", "-q", "--force", str(job)]).exit_code == 0
    assert (hop / "out" / "anim.json").read_bytes() == data


def test_lottie_as_the_only_output_and_a_folder_refused(hop):
    job = hop / "job.yaml"
    text = job.read_text()
    job.write_text(text.replace("  frames: out/frames\n  animation: out/animation.svg", "  lottie: out/anim.json"))
    res = runner.invoke(app, ["run", str(job)])
    assert res.exit_code == 0 and "anim.json" in res.output
    assert sorted(os.listdir(hop / "out")) == [".svgretarget-manifest.json", "anim.json"]
    (hop / "out" / "dir.json").mkdir()
    job.write_text(text.replace("  frames: out/frames\n  animation: out/animation.svg", "  lottie: out/dir.json"))
    res = runner.invoke(app, ["run", str(job)])
    assert res.exit_code == 1 and "output.lottie" in res.output and "is a folder" in res.output


def test_interpolate_keys_linearly_and_closes_the_loop(hop):
    from lottie.importers.core import import_lottie

    job = _with_lottie(hop / "job.yaml", write="interpolate: true")
    assert runner.invoke(app, ["run", "-q", str(job)]).exit_code == 0
    anim = import_lottie(str(hop / "out" / "anim.json"))
    for layer in anim.layers:
        kfs = layer.shapes[0].shape.keyframes
        assert [k.time for k in kfs] == list(range(25)) and not any(k.hold for k in kfs[:-1])
        assert kfs[-1].value.vertices == kfs[0].value.vertices  # back to the first frame, as the SMIL
    raw = json.loads((hop / "out" / "anim.json").read_text())
    k = raw["layers"][0]["shapes"][0]["ks"]["k"][0]
    assert k["i"] == {"x": [1], "y": [1]} and k["o"] == {"x": [0], "y": [0]}


def test_polylines_are_vertices_without_tangents(hop):
    from lottie.importers.core import import_lottie

    job = _with_lottie(hop / "job.yaml", write="curves: polyline")
    assert runner.invoke(app, ["run", "-q", str(job)]).exit_code == 0
    anim = import_lottie(str(hop / "out" / "anim.json"))
    d = (hop / "out" / "frames" / "frame-0001.svg").read_text()
    for layer in anim.layers:
        b = layer.shapes[0].shape.keyframes[0].value
        assert b.closed and len(b.vertices) == 256  # the samples, as the frame file's polygon
        assert all(p[0] == 0 and p[1] == 0 for p in b.in_tangents + b.out_tangents)
        x, y = b.vertices[1]
        assert f" {x:g},{y:g} " in d


def test_retarget_and_apply_take_lottie(hop, tmp_path):
    out = tmp_path / "r"
    res = runner.invoke(app, ["retarget", str(hop / "source_keys.svg"), str(hop / "target_keys.svg"),
                              str(hop / "source_frames.svg"), "-o", str(out / "frames"), "--lottie",
                              str(out / "a.json"), "--motion", str(out / "m.json")])
    assert res.exit_code == 0, res.output
    assert "a.json" in res.output
    res = runner.invoke(app, ["apply", str(out / "m.json"), str(hop / "target_keys.svg"), "--lottie",
                              str(tmp_path / "b.json")])
    assert res.exit_code == 0, res.output
    # the same motion on the same target: the same file
    assert (tmp_path / "b.json").read_bytes() == (out / "a.json").read_bytes()
    assert "b.json" in json.loads((tmp_path / ".svgretarget-manifest.json").read_text())["files"]


def test_page_size_maps_the_viewbox(hop):
    # frames drawn at 300 x 225 px on a 400 x 300 viewBox: the layers scale by 0.75
    src = hop / "source_frames.svg"
    src.write_text(src.read_text().replace('width="400" height="300"', 'width="300px" height="225"', 1))
    job = _with_lottie(hop / "job.yaml")
    assert runner.invoke(app, ["run", "-q", str(job)]).exit_code == 0
    raw = json.loads((hop / "out" / "anim.json").read_text())
    assert (raw["w"], raw["h"]) == (300, 225)
    assert raw["layers"][0]["ks"]["s"]["k"] == [75, 75, 100]


# -- the real player ---------------------------------------------------------------------------


@pytest.fixture(scope="session")
def player(need):
    """lottie-web's player script (npm 5.x, installed once into tests/.cache/)."""
    if not os.path.exists(PLAYER):
        npm = shutil.which("npm")
        need("npm", npm)
        try:
            subprocess.run(["npm", "install", "--no-save", "--no-audit", "--no-fund", "--prefix", CACHE,
                            "lottie-web@5"], check=True, capture_output=True, timeout=300)
        except (OSError, subprocess.SubprocessError) as exc:
            if os.environ.get("CI"):
                pytest.fail(f"npm install lottie-web@5 failed: {exc}")
            pytest.skip(f"npm install lottie-web@5 failed: {exc}")
    with open(os.path.join(CACHE, "node_modules", "lottie-web", "package.json"), encoding="utf-8") as fh:
        assert json.load(fh)["version"].startswith("5.")
    with open(PLAYER, encoding="utf-8") as fh:
        return fh.read()


class Player:
    """One page with lottie-web playing an animation (passed as ``animationData``: a file://
    fetch is blocked), stopped at a frame for each screenshot."""

    def __init__(self, browser, script, path):
        with open(path, encoding="utf-8") as fh:
            data = json.load(fh)
        self.page = browser.new_page(viewport={"width": 400, "height": 300})
        self.page.set_content(f'<html><body style="margin:0;background:#fff"><div id="c" style="width:'
                              f'{data["w"]}px;height:{data["h"]}px"></div></body></html>')
        self.page.add_script_tag(content=script)
        self.page.evaluate("""(data) => { window.anim = lottie.loadAnimation({container: document.getElementById('c'),
            renderer: 'svg', loop: false, autoplay: false, animationData: data}); }""", data)

    def at(self, pixels, frame: float):
        self.page.evaluate(f"() => window.anim.goToAndStop({frame}, true)")
        self.page.wait_for_timeout(30)
        return pixels(self.page.screenshot())

    def close(self):
        self.page.close()


def svg_shot(browser, pixels, path):
    page = browser.new_page(viewport={"width": 400, "height": 300})
    page.goto(path.as_uri())
    png = page.screenshot()
    page.close()
    return pixels(png)


def iou(a, b) -> float:
    return float((a & b).sum() / max((a | b).sum(), 1))


def _compare(browser, pixels, player, out, frames, time):
    """IoU of what is drawn at all (< 250) and of the dark strokes and eyes (< 128), per frame."""
    lp = Player(browser, player, out / "anim.json")
    try:
        rows = []
        for k in frames:
            got = lp.at(pixels, time(k))
            want = svg_shot(browser, pixels, out / "frames" / f"frame-{k + 1:04d}.svg")
            assert 500 < (want < 250).sum() < 0.5 * want.size  # a character, not an empty page
            rows.append((iou(got < 250, want < 250), iou(got < 128, want < 128)))
        return rows
    finally:
        lp.close()


def test_lottie_web_draws_the_frame_files_at_mid_frame(browser, pixels, player, hop_lottie):
    rows = _compare(browser, pixels, player, hop_lottie, (0, 11, 23), lambda k: k + 0.5)
    assert min(min(r) for r in rows) >= 0.97, rows
    # and a frame shows its own pose, not a neighbour's
    lp = Player(browser, player, hop_lottie / "anim.json")
    other = lp.at(pixels, 15.5)
    lp.close()
    want = svg_shot(browser, pixels, hop_lottie / "frames" / "frame-0012.svg")
    assert iou(other < 250, want < 250) < 0.9


def test_lottie_web_tweened_hits_each_frame_on_its_key(browser, pixels, player, hop):
    job = _with_lottie(hop / "job.yaml", write="interpolate: true")
    assert runner.invoke(app, ["run", "-q", str(job)]).exit_code == 0
    rows = _compare(browser, pixels, player, hop / "out", (0, 11, 23), lambda k: k)
    assert min(min(r) for r in rows) >= 0.97, rows


def test_lottie_web_keeps_holes_open_paths_and_stroke_only_parts(browser, pixels, player, glyph_lottie):
    rows = _compare(browser, pixels, player, glyph_lottie, (0, 11, 23), lambda k: k + 0.5)
    assert min(min(r) for r in rows) >= 0.97, rows


def test_lottie_web_draws_a_scaled_page(browser, pixels, player, hop):
    src = hop / "source_frames.svg"
    src.write_text(src.read_text().replace('width="400" height="300"', 'width="300" height="225"', 1))
    job = _with_lottie(hop / "job.yaml")
    assert runner.invoke(app, ["run", "-q", str(job)]).exit_code == 0
    rows = _compare(browser, pixels, player, hop / "out", (0, 23), lambda k: k + 0.5)
    assert min(min(r) for r in rows) >= 0.97, rows


@pytest.fixture
def glyph_lottie(tmp_path, hop_module):
    """A target with a hole (drawn the other way round), an open stroked whisker and a part with
    fill only (the glyph job of test_parts)."""
    from svgretarget.testing import bezier_path_data, layered_svg, redraw

    h = hop_module
    keys = ["rest", "squash", "stretch"]
    rings = []
    for body in h.TGT_BODY:
        c = body.mean()
        hole = redraw(c + 0.45 * (body - c), reverse=True)
        rings.append([("ring", bezier_path_data(body) + " " + bezier_path_data(hole)),
                      ("ear", bezier_path_data(c + 0.2 * (body - c) - 40j)),
                      ("whisker", f"M{c.real - 30:.3f},{c.imag + 10:.3f} C{c.real - 20:.3f},{c.imag + 5:.3f} "
                                  f"{c.real - 10:.3f},{c.imag + 5:.3f} {c.real:.3f},{c.imag + 12:.3f}")])
    (tmp_path / "tk.svg").write_text(layered_svg(list(zip(keys, rings)), styles=[
        "fill:#333;fill-rule:nonzero", "fill:#c33;opacity:0.8",
        "fill:none;stroke:#000;stroke-width:3;stroke-linecap:round"]))
    shutil.copy(f"{h.HERE}/source_keys.svg", tmp_path / "sk.svg")
    shutil.copy(f"{h.HERE}/source_frames.svg", tmp_path / "fr.svg")
    (tmp_path / "job.yaml").write_text("source: {keys: sk.svg, frames: fr.svg}\ntarget: {keys: tk.svg}\n"
                                       "output: {frames: out/frames, lottie: out/anim.json}\n")
    res = runner.invoke(app, ["run", "-q", str(tmp_path / "job.yaml")])
    assert res.exit_code == 0, res.output
    return tmp_path / "out"
