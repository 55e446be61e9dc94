"""The clip example (examples/clip): a GIF in, the ghost drawn in the key-pose file, the job run;
and the reader's handling of a key-pose file's guide and draw sublayers."""

from __future__ import annotations

import importlib.util
import os
import shutil

import numpy as np
import pytest

from svgretarget.errors import InputError
from svgretarget.io.svgread import read_drawing, read_layers

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CLIP = os.path.join(ROOT, "examples", "clip")


def _outlines(folder):
    names = sorted(f for f in os.listdir(folder) if f.endswith(".svg"))
    return [[z for p in read_drawing(os.path.join(folder, f))[0].parts for z in p.contours] for f in names]


def test_target_keys_are_read_from_the_draw_sublayers():
    doc = read_layers(os.path.join(CLIP, "target_keys.svg"))
    assert len(doc.layers) == 3
    # the guide (the traced source, one part 'figure') is skipped: body and eye are left
    assert [[p.label for p in d.parts] for d in doc.layers] == [["body", "eye"]] * 3


def test_an_undrawn_key_pose_file_says_so(tmp_path):
    bad = tmp_path / "key_poses.svg"
    shutil.copy(os.path.join(CLIP, "key_poses.svg"), bad)
    with pytest.raises(InputError, match="key_poses.svg: layer 'key 1: frame 8' has no drawable paths outside "
                                         "its guide sublayer") as exc:
        read_layers(str(bad))
    assert "\n" not in str(exc.value)


def test_clip_job_runs(tmp_path, hop_module):
    pytest.importorskip("PIL")
    iio = pytest.importorskip("imageio.v3")
    pytest.importorskip("imageio_ffmpeg")
    pytest.importorskip("skimage")  # the raster extra traces the GIF
    if importlib.util.find_spec("resvg_py") is None and importlib.util.find_spec("cairosvg") is None:
        pytest.skip("the clip's side_by_side.mp4 needs the render extra (resvg-py)")
    from svgretarget.config import load_job
    from svgretarget.pipeline import run
    from svgretarget.testing import scenario_error

    for name in ("hop.gif", "target_keys.svg", "job.yaml"):
        shutil.copy(os.path.join(CLIP, name), tmp_path / name)
    run(load_job(str(tmp_path / "job.yaml")))
    got = _outlines(tmp_path / "out" / "frames")
    assert len(got) == 24
    video = iio.imread(tmp_path / "out" / "side_by_side.mp4")
    assert video.shape[:3] == (24, 300, 800)  # source | result, each 400 wide
    # the ghost as the hop example knows it should be, from its exact blends and similarities
    err = scenario_error(got, hop_module.truth())
    print(f"clip example: retarget error to the truth mean {err.mean():.4f} %, max {err.max():.4f} %")
    assert np.isfinite(err).all() and err.mean() < 0.25
