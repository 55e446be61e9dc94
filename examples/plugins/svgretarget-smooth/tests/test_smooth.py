import os
import shutil

import numpy as np
import pytest
from typer.testing import CliRunner

from svgretarget.pipeline import StageRegistry, validate_stage
from svgretarget_smooth import Smooth, smooth_weights

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", "..", ".."))


def test_is_a_valid_stage():
    assert validate_stage(Smooth, "smooth") is Smooth


def test_smoothing_reduces_jitter_and_keeps_the_sum():
    rng = np.random.default_rng(0)
    t = np.linspace(0, 1, 60)
    clean = np.stack([np.stack([t, 1 - t], -1)] * 3, axis=1)  # (F, B, K)
    noisy = clean + rng.normal(0, 0.05, clean.shape)
    noisy /= noisy.sum(-1, keepdims=True)
    out = smooth_weights(noisy, 2.0)
    assert np.allclose(out.sum(-1), 1)
    assert np.abs(out - clean)[5:-5].mean() < 0.5 * np.abs(noisy - clean)[5:-5].mean()
    assert smooth_weights(noisy, 0) is noisy


def test_registered_through_the_entry_point():
    names = StageRegistry.installed().names()
    if "smooth" not in names:
        if os.environ.get("CI"):
            pytest.fail("the plugin is not installed (.ci/run installs it)")
        pytest.skip("svgretarget-smooth is not installed")
    assert StageRegistry.installed().origin("smooth").startswith("svgretarget-smooth")


def test_runs_in_a_job(tmp_path):
    from svgretarget.cli import app

    dst = tmp_path / "hop"
    shutil.copytree(os.path.join(ROOT, "examples", "hop"), dst, ignore=shutil.ignore_patterns("out"))
    use = "smooth" if "smooth" in StageRegistry.installed().names() else "svgretarget_smooth:Smooth"
    (dst / "job.yaml").write_text(
        "source: {keys: source_keys.svg, frames: source_frames.svg}\ntarget: {keys: target_keys.svg}\n"
        "output: {frames: out}\n"
        f"pipeline: [load, sample, register, fourier, multiscale, {{use: '{use}', with: {{sigma: 1.5}}}}, retarget, write]\n")
    res = CliRunner().invoke(app, ["run", str(dst / "job.yaml")])
    assert res.exit_code == 0, res.output
    assert len([f for f in os.listdir(dst / "out") if f.startswith("frame-")]) == 24
