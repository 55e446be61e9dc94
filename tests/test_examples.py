"""Every shipped example runs with one command, and its SVGs are what its generator makes."""

import importlib.util
import os
import shutil

import pytest
from typer.testing import CliRunner

from svgretarget.io.svgread import read_layers

EXAMPLES = ["hop", "frog_rabbit", "walker", "jumper"]


@pytest.mark.parametrize("name", EXAMPLES)
def test_example_runs(tmp_path, root, name):
    from svgretarget.cli import app

    dst = tmp_path / name
    shutil.copytree(os.path.join(root, "examples", name), dst, ignore=shutil.ignore_patterns("out"))
    res = CliRunner().invoke(app, ["run", str(dst / "job.yaml")])
    assert res.exit_code == 0, res.output
    frames = read_layers(str(dst / "source_frames.svg")).layers
    written = [f for f in os.listdir(dst / "out" / "frames") if f.startswith("frame-")]
    assert len(written) == len(frames) >= 20
    keys = read_layers(str(dst / "source_keys.svg")).layers
    assert len(keys) == len(read_layers(str(dst / "target_keys.svg")).layers) >= 3


@pytest.mark.parametrize("name", EXAMPLES)
def test_example_files_are_regenerated_identically(tmp_path, root, name, monkeypatch):
    path = os.path.join(root, "examples", name, "make_example.py")
    spec = importlib.util.spec_from_file_location(f"make_{name}", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    monkeypatch.setattr(mod, "HERE", str(tmp_path))
    mod.main()
    for f in ("source_keys.svg", "source_frames.svg", "target_keys.svg"):
        with open(os.path.join(root, "examples", name, f)) as fh:
            assert (tmp_path / f).read_text() == fh.read(), f


def test_jumper_never_stands_on_its_head(tmp_path, root):
    # the jumper's frames are drawn upright (its make_example.py turns nothing); before tracking,
    # 8 of its 36 frames were fitted turned by 99 to 180 degrees, and the target drawn so
    import json

    import numpy as np

    from svgretarget.cli import app

    dst = tmp_path / "jumper"
    shutil.copytree(os.path.join(root, "examples", "jumper"), dst, ignore=shutil.ignore_patterns("out"))
    res = CliRunner().invoke(app, ["capture", str(dst / "job.yaml"), "-o", str(dst / "m.json")])
    assert res.exit_code == 0, res.output
    frames = json.loads((dst / "m.json").read_text())["frames"]
    turn = np.degrees(np.angle([complex(*f["scale"]) for f in frames]))
    assert len(turn) == 36 and np.abs(turn).max() < 30, turn.round(0)
    weights = np.array([f["weights"][0] for f in frames])
    assert weights.min() >= -0.25 - 1e-9  # the trust region: no pose fitted by wild extrapolation


def test_frog_rabbit_paths_are_as_light_as_the_keys(tmp_path, root):
    # the rabbit's body has 48 nodes in each key; with equal segments it came out with 192
    import re

    from defusedxml import ElementTree as ET

    from svgretarget.cli import app
    from svgretarget.io.pathdata import parse

    dst = tmp_path / "frog_rabbit"
    shutil.copytree(os.path.join(root, "examples", "frog_rabbit"), dst, ignore=shutil.ignore_patterns("out"))
    res = CliRunner().invoke(app, ["run", str(dst / "job.yaml")])
    assert res.exit_code == 0, res.output
    svg = "{http://www.w3.org/2000/svg}"
    sodipodi = "{http://sodipodi.sourceforge.net/DTD/sodipodi-0.dtd}nodetypes"
    layered = ET.parse(str(dst / "out" / "layered.svg")).getroot()
    paths = list(layered.iter(svg + "path"))
    assert paths
    for p in paths:
        # a letter per node of the path data (a closed subpath ends on its first node again)
        nodes = sum(len(segs) + 1 for segs, _ in parse(p.get("d")))
        types = p.get(sodipodi)
        assert types and set(types) <= set("cs") and len(types) == nodes, (p.get("id"), types)
        if p.get("id").startswith("body-"):
            assert nodes - 1 <= 1.5 * 48
    # every frame of the animation has the same commands, so that d interpolates
    anim = ET.parse(str(dst / "out" / "animation.svg")).getroot()
    for a in anim.iter(svg + "animate"):
        shapes = {re.sub(r"[^A-Za-z]", "", v) for v in a.get("values").split(";")}
        assert len(shapes) == 1


def _bulged(cx, cy, w, h, b=0.12):
    """A w x h box whose sides bulge out by b of their length: four corners, one cubic a side."""
    x0, y0, x1, y1 = cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2
    bw, bh = b * w, b * h
    return (f"M {x0},{y0} C {x0 + 0.3 * w},{y0 - bh} {x0 + 0.7 * w},{y0 - bh} {x1},{y0} "
            f"C {x1 + bw},{y0 + 0.3 * h} {x1 + bw},{y0 + 0.7 * h} {x1},{y1} "
            f"C {x0 + 0.7 * w},{y1 + bh} {x0 + 0.3 * w},{y1 + bh} {x0},{y1} "
            f"C {x0 - bw},{y0 + 0.7 * h} {x0 - bw},{y0 + 0.3 * h} {x0},{y0} Z")


def test_corners_the_artist_drew_stay_cusps_in_the_layered_file(hop):
    # the hop's motion on a target whose body has four corners and curved sides in every key
    import numpy as np
    from defusedxml import ElementTree as ET

    from svgretarget.cli import app
    from svgretarget.io.pathdata import parse
    from svgretarget.testing import layered_svg

    # squares, so that a corner is at the same fraction of the outline in every key (the keys are
    # blended at equal arc-length parameters: corners at other fractions would blend into two)
    keys = [("rest", [("body", _bulged(220, 200, 80, 80))]), ("squash", [("body", _bulged(225, 210, 100, 100, 0.06))]),
            ("stretch", [("body", _bulged(215, 185, 64, 64, 0.16))])]
    (hop / "target_keys.svg").write_text(layered_svg(keys))
    job = (hop / "job.yaml").read_text().replace("  animation: out/animation.svg", "  layered: out/layered.svg")
    (hop / "job.yaml").write_text(job)
    res = CliRunner().invoke(app, ["run", str(hop / "job.yaml")])
    assert res.exit_code == 0, res.output
    svg = "{http://www.w3.org/2000/svg}"
    sodipodi = "{http://sodipodi.sourceforge.net/DTD/sodipodi-0.dtd}nodetypes"
    paths = list(ET.parse(str(hop / "out" / "layered.svg")).getroot().iter(svg + "path"))
    assert len(paths) == len(read_layers(str(hop / "source_frames.svg")).layers)
    for p in paths:
        (segs, closed), = parse(p.get("d"))
        types = p.get(sodipodi)
        assert closed and len(types) == len(segs) + 1 and types[-1] == types[0]
        assert types.count("c") - (types[0] == "c") == 4 and len(segs) <= 1.5 * 4, types
        ctrl = np.array([pts for _, pts in segs])
        into, out = ctrl[:, 3] - ctrl[:, 2], np.roll(ctrl[:, 1] - ctrl[:, 0], -1)
        turn = np.degrees(np.abs(np.angle(out * np.conj(into))))  # at the node after each segment
        cusp = np.array([t == "c" for t in types[1:]])
        assert np.all(turn[cusp] > 20) and np.all(turn[~cusp] < 0.5), (types, turn.round(1))
