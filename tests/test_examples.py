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
