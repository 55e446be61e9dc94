"""Keys taken from frames of a clip aligned to the first (``source.keys: {frames: [...], align}``):
known similarities recovered, the whole drawing moved, a retarget that reproduces known frames,
and ``align: false`` keeping each key in its frame's pose."""

import os

import numpy as np
import pytest

from svgretarget.config import parse_job
from svgretarget.core.contour import orient, resample
from svgretarget.core.fourier import descriptors
from svgretarget.core.metrics import chamfer_percent
from svgretarget.core.register import align_similarity
from svgretarget.io.svgread import read_drawing
from svgretarget.pipeline import run
from svgretarget.testing import blob, layered_svg, polyline_path_data

#: One asymmetric shape; and a near-symmetric one (an ellipse with a faint third harmonic),
#: which fits almost as well turned by half a turn.
SHAPE = blob([(2, 0.08, 0.3), (3, 0.06, 1.1), (5, 0.03, 0.2)], samples=1024, aspect=0.8)
OVAL = blob([(3, 0.01, 0.5)], samples=1024, aspect=0.6)
SIMS = [(1.0, 0.0), (1.3 * np.exp(0.5j), 40 + 10j), (0.7 * np.exp(-0.6j), -25 + 60j), (1.1 * np.exp(0.2j), 5j)]


def _desc(outlines, n=256):
    return descriptors(np.array([resample(orient(z), n) for z in outlines]))


@pytest.mark.parametrize("shape", [SHAPE, OVAL], ids=["asymmetric", "near-symmetric"])
def test_one_shape_under_known_similarities_is_aligned_to_the_first(shape):
    # frame k = q_k * shape + u_k, drawn from its own start point: the similarity onto frame 0
    # is z -> (q_0 / q_k) (z - u_k) + u_0
    q = [s for s, _ in SIMS]
    u = [t for _, t in SIMS]
    frames = [np.roll(s * shape + t, 97 * i) for i, (s, t) in enumerate(SIMS)]
    scale, move = align_similarity(_desc(frames))
    want = np.array([q[0] / qk for qk in q])
    assert np.allclose(scale, want, rtol=1e-6, atol=1e-6)
    assert np.allclose(move, [u[0] - w * uk for w, uk in zip(want, u)], atol=1e-5)
    for s, t, z in zip(scale, move, frames):
        assert chamfer_percent([s * z + t], [frames[0]]) < 1e-3  # samples interleave: not 0


def test_a_half_turn_rival_is_not_taken():
    # the oval turned 200 degrees is matched exactly turned back by 200 (160), almost as well
    # by 20: the smaller turn wins; turned 20 degrees, it is turned back by 20
    for turn in (200, 20):
        scale, _ = align_similarity(_desc([OVAL, np.exp(np.radians(turn) * 1j) * OVAL]))
        assert np.degrees(np.angle(scale[1])) == pytest.approx(-20.0, abs=1.0)


def _clip(seed=0, count=18, poses=3):
    """Frames blending ``poses`` poses of one blob (1: the one shape) under a similarity that
    turns, grows and moves along the clip; the poses themselves are frames 1, 7 and 13."""
    rng = np.random.default_rng(seed)
    base = [(2, 0.06, 0.4), (3, 0.05, 1.2), (4, 0.03, 2.0)]
    shapes = [blob([(h, a + rng.uniform(-0.03, 0.03), p + rng.uniform(-0.4, 0.4)) for h, a, p in base],
                   samples=1024, aspect=rng.uniform(0.8, 1.2)) for _ in range(poses)]
    out = []
    for i in range(count):
        seg, t = divmod(i, 6)
        w = np.zeros(poses)
        w[seg % poses] += 1 - t / 6
        w[(seg + 1) % poses] += t / 6
        s = 50 * np.exp(0.015 * i) * np.exp(1j * (0.3 + 0.04 * i))
        out.append(np.roll(s * sum(a * z for a, z in zip(w, shapes)) + 200 + 150j + 3 * i + 2j * i,
                           int(rng.integers(1024))))
    return out


KEYS = (0, 6, 12)


def _job(tmp_path, frames, target, align):
    (tmp_path / "frames.svg").write_text(
        layered_svg([(f"f{i + 1}", [("body", polyline_path_data(z[::2], 4))]) for i, z in enumerate(frames)]))
    (tmp_path / "target.svg").write_text(
        layered_svg([(f"key {i + 1}", [("body", polyline_path_data(z[::2], 4))]) for i, z in enumerate(target)]))
    keys = {"frames": [i + 1 for i in KEYS]}
    if align is not None:
        keys["align"] = align
    return parse_job({"source": {"keys": keys, "frames": "frames.svg"}, "target": {"keys": "target.svg"},
                      "output": {"frames": "out"}}, str(tmp_path))


def _error(folder, frames):
    """Mean chamfer error (% of the diagonal) of the frames written to ``folder/out``."""
    names = sorted(f for f in os.listdir(folder / "out") if f.endswith(".svg"))
    assert len(names) == len(frames)
    got = [[z for p in read_drawing(str(folder / "out" / f))[0].parts for z in p.contours] for f in names]
    return float(np.mean([chamfer_percent(r, [z]) for r, z in zip(got, frames)]))


def test_key_frames_of_one_shape_come_out_on_the_first(tmp_path):
    frames = _clip(poses=1)
    job = run(_job(tmp_path, frames, [frames[i] for i in KEYS], None))  # align: true by default
    for d in job.source_keys.layers:
        assert chamfer_percent([d.parts[0].contours[0]], [frames[0]]) < 0.01


def _aligned(frames):
    """The key frames as the guides show them, and as an artist drawing the same character over
    them would draw the target."""
    keys = [frames[i] for i in KEYS]
    s, t = align_similarity(_desc(keys))
    return [si * z + ti for si, ti, z in zip(s, t, keys)]


def test_a_retarget_on_aligned_key_frames_reproduces_the_frames(tmp_path):
    frames = _clip()
    (tmp_path / "on").mkdir()
    (tmp_path / "off").mkdir()
    run(_job(tmp_path / "on", frames, _aligned(frames), True))
    on = _error(tmp_path / "on", frames)
    # align: false keeps each key in its frame's pose (read as drawn), and reproduces the frames
    # worse: the keys are turned and sized against each other, which the register stage keeps
    raw = [frames[i] for i in KEYS]
    job = run(_job(tmp_path / "off", frames, raw, False))
    for d, z in zip(job.source_keys.layers, raw):
        assert chamfer_percent([d.parts[0].contours[0]], [z]) < 0.01
    off = _error(tmp_path / "off", frames)
    print(f"self-retarget error: aligned {on:.4f} %, not aligned {off:.4f} %")
    assert on < 0.08 and on < 0.5 * off, (on, off)  # measured 0.053 and 0.140
