"""``svgretarget keys``: key poses suggested on sequences built from known keys, the key-pose file's
structure, and the error table for K-2 .. K+2 keys."""

import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from typer.testing import CliRunner

from svgretarget.api import capture_retarget
from svgretarget.cli import app
from svgretarget.core import keyposes
from svgretarget.core.contour import orient, resample
from svgretarget.core.fourier import descriptors
from svgretarget.core.metrics import chamfer_percent
from svgretarget.testing import layered_svg, limbs_outline, polyline_path_data

INK = "{http://www.inkscape.org/namespaces/inkscape}"
SODI = "{http://sodipodi.sourceforge.net/DTD/sodipodi-0.dtd}"


def known_keys_sequence(k=3, frames=30, seed=0):
    """K poses of a body with limbs; frames are Dirichlet blends of them under a drifting
    similarity, each drawn from its own start point; the keys themselves are frames ``truth``."""
    rng = np.random.default_rng(seed)
    base = np.array([0.3, 1.9, 3.5, 4.9])
    keys = [limbs_outline(base + rng.uniform(-0.4, 0.4, 4), rng.uniform(0.3, 1.0, 4), n=1024, width=0.35)
            for _ in range(k)]
    w = rng.dirichlet(np.full(k, 0.7), frames)
    truth = sorted(rng.choice(frames, k, replace=False).tolist())
    w[truth] = np.eye(k)
    turn = np.cumsum(rng.normal(0, 0.08, frames))
    size = 60 * np.exp(np.cumsum(rng.normal(0, 0.02, frames)))
    move = 200 + 150j + np.cumsum(rng.normal(0, 2, frames) + 1j * rng.normal(0, 2, frames))
    outlines = [np.roll(size[i] * np.exp(1j * turn[i]) * sum(a * z for a, z in zip(w[i], keys)) + move[i],
                        int(rng.integers(1024))) for i in range(frames)]
    return keys, outlines, truth


def desc(outlines, n):
    return descriptors(np.array([[resample(orient(z), n)] for z in outlines]))


@pytest.fixture(scope="module")
def sequence():
    return known_keys_sequence()


@pytest.fixture(scope="module")
def frames_file(tmp_path_factory, sequence):
    _, outlines, _ = sequence
    path = tmp_path_factory.mktemp("keys") / "frames.svg"
    path.write_text(layered_svg([(f"f{i + 1}", [polyline_path_data(z[::4], 3)]) for i, z in enumerate(outlines)]))
    return path


@pytest.fixture(scope="module")
def keys_run(frames_file, tmp_path_factory):
    out = tmp_path_factory.mktemp("keys-out") / "key_poses.svg"
    res = CliRunner().invoke(app, ["keys", str(frames_file), "-k", "3", "-o", str(out)])
    assert res.exit_code == 0, res.output
    return out, res.output


def test_greedy_reaches_the_true_keys_fit_error(sequence):
    keys, outlines, truth = sequence
    report = desc(outlines, 128)
    true_err = keyposes.model_errors(report, keyposes.key_descriptors(desc(keys, 128), range(3))).mean()
    chosen = keyposes.select(desc(outlines, 64), 3).keys(3)
    err = keyposes.model_errors(report, keyposes.key_descriptors(report, chosen)).mean()
    assert err <= 1.5 * true_err, (chosen, truth, err, true_err)


def test_suggested_keys_self_retarget_within_1_5x_of_the_true_keys(sequence):
    keys, outlines, _ = sequence
    chosen = keyposes.select(desc(outlines, 64), 3).keys(3)

    def self_error(k):
        job = capture_retarget(k, outlines, k)
        return np.mean([chamfer_percent(list(r), [z]) for r, z in zip(job.result, outlines)])

    assert self_error([outlines[i] for i in chosen]) <= 1.5 * self_error(keys)


def test_kmedoids_selects_k_distinct_frames(sequence):
    _, outlines, _ = sequence
    sel = keyposes.select(desc(outlines, 64), 3, "kmedoids", upto=5)
    assert [len(set(sel.keys(j))) for j in range(1, 6)] == [1, 2, 3, 4, 5]


def test_key_pose_file_has_a_layer_per_pose_with_locked_guide_and_empty_draw_sublayer(keys_run):
    out, text = keys_run
    chosen = [int(x) for x in re.search(r"frames ([\d, ]+)\)", text).group(1).split(", ")]
    root = ET.parse(out).getroot()
    layers = [g for g in root if g.get(INK + "groupmode") == "layer"]
    assert len(layers) == 3
    for i, (layer, num) in enumerate(zip(layers, chosen)):
        assert layer.get(INK + "label").startswith(f"key {i + 1}: frame {num}")
        assert ("display:none" in (layer.get("style") or "")) == (i > 0)
        guide, draw = list(layer)
        assert guide.get(INK + "groupmode") == draw.get(INK + "groupmode") == "layer"
        assert guide.get(SODI + "insensitive") == "true"
        assert re.search(r"opacity:0?\.\d+", guide.get("style"))
        assert f"frame {num}" in guide.get(INK + "label")
        assert len(guide.findall("{http://www.w3.org/2000/svg}path")) == 1
        assert len(draw) == 0 and "draw" in draw.get(INK + "label")


def test_guide_holds_the_source_frame(keys_run, frames_file):
    from svgretarget.io.svgread import read_layers

    out, text = keys_run
    num = int(re.search(r"frames (\d+)", text).group(1))
    frame = read_layers(str(frames_file)).layers[num - 1].parts[0].contours[0]
    root = ET.parse(out).getroot()
    d = root.find(".//{http://www.w3.org/2000/svg}path").get("d")
    pts = np.array([complex(*map(float, p.split(","))) for p in d.strip("MZ").split()])
    assert chamfer_percent(pts, frame) < 0.01


def test_error_table_for_k_minus_2_to_k_plus_2(keys_run):
    _, text = keys_run
    rows = [line for line in text.splitlines() if re.match(r"^[> ]\s+\d+\s+[\d.]+\s+[\d.]+\s+[\d.]+\s", line)]
    counts = [int(r[1:].split()[0]) for r in rows]
    assert counts == [1, 2, 3, 4, 5]
    assert [r[0] for r in rows] == [" ", " ", ">", " ", " "]
    means = [float(r[1:].split()[1]) for r in rows]
    assert means[0] > means[2] > means[4]  # more keys explain more
    assert all(len(r.split("  ")[-1].split(", ")) == c for r, c in zip(rows, counts))


def test_keys_reads_a_folder_and_a_glob(tmp_path, sequence):
    _, outlines, _ = sequence
    folder = tmp_path / "frames"
    folder.mkdir()
    for i, z in enumerate(outlines[:12]):
        (folder / f"f{i:02d}.svg").write_text(layered_svg([("f", [polyline_path_data(z[::8], 3)])]))
    for spec in (str(folder), str(folder / "f0*.svg")):
        out = tmp_path / "kp.svg"
        res = CliRunner().invoke(app, ["keys", spec, "-k", "2", "-o", str(out), "--force"])
        assert res.exit_code == 0, res.output
        assert len([g for g in ET.parse(out).getroot() if g.get(INK + "groupmode") == "layer"]) == 2


def test_keys_refuses_to_overwrite_a_foreign_file_and_too_many_keys(tmp_path, frames_file):
    out = tmp_path / "mine.svg"
    out.write_text("<svg/>")
    res = CliRunner().invoke(app, ["keys", str(frames_file), "-k", "2", "-o", str(out)])
    assert res.exit_code == 1 and "will not overwrite" in res.output
    res = CliRunner().invoke(app, ["keys", str(frames_file), "-k", "99", "-o", str(tmp_path / "x.svg")])
    assert res.exit_code == 1 and "cannot choose 99 keys" in res.output


def test_keys_reads_raster_frames_too(tmp_path):
    # a folder of PNG frames goes through the frame reader and the trace stage, as a job's would
    import subprocess
    import sys

    import numpy as np
    from PIL import Image, ImageDraw

    from svgretarget.testing import blob

    pytest.importorskip("skimage")
    for i in range(10):
        z = 120 + 40 * blob([(2, 0.1 + 0.03 * i, 0.0), (3, 0.05, 0.3 * i)], samples=400)
        im = Image.new("RGB", (240, 240), "white")
        ImageDraw.Draw(im).polygon([(p.real, p.imag) for p in z], fill="black")
        im.save(tmp_path / f"f{i:02d}.png")
    out = tmp_path / "kp.svg"
    res = subprocess.run([sys.executable, "-m", "svgretarget", "keys", str(tmp_path), "-k", "3", "-o", str(out)],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert "3 key poses" in res.stdout and out.read_text().count('inkscape:groupmode="layer"') >= 3
    assert np.isfinite([float(x) for x in res.stdout.split("\n")[3].split()[1:4]]).all()


def test_a_long_clip_is_searched_on_an_even_spread_and_reported_on_every_frame(frames_file):
    # 30 frames, 10 searched: the keys are among the spread, the table is over all 30 frames
    from svgretarget import keys as kp

    whole, *_ = kp.suggest(str(frames_file), 3)
    spread, *_ = kp.suggest(str(frames_file), 3, search_frames=10)
    among = set(int(i) + 1 for i in np.linspace(0, 29, 10).round())
    assert set(spread.frames) <= among and len(spread.frames) == 3
    search, report, *_ = kp.read_frames(str(frames_file), 64, 128)
    row = next(r for r in spread.table if r.count == 3)
    assert row.mean == pytest.approx(keyposes.error_row(report, [f - 1 for f in spread.frames]).mean)
    assert row.mean <= 2 * next(r for r in whole.table if r.count == 3).mean  # still a good set
