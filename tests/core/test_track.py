"""Tracking through a sequence (core.track) and the cases where the answer is known exactly."""

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from svgretarget.api import capture_retarget
from svgretarget.core.track import TrackOptions, choose, transition_costs, viterbi
from svgretarget.testing import blob, limbs_outline, redraw, scenario_error

DEG = np.pi / 180


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 5), st.integers(1, 3), st.integers(0, 2**32 - 1))
def test_viterbi_finds_the_least_cost_path(frames, hyps, seed):
    rng = np.random.default_rng(seed)
    unary = rng.uniform(0, 3, (frames, hyps))
    trans = rng.uniform(0, 3, (max(frames - 1, 0), hyps, hyps))

    def cost(path):
        return sum(unary[f, h] for f, h in enumerate(path)) + sum(
            trans[f, path[f], path[f + 1]] for f in range(frames - 1))

    best = min(cost(p) for p in itertools.product(range(hyps), repeat=frames))
    assert cost(viterbi(unary, trans)) == pytest.approx(best)


def _viterbi_by_arrays(unary, transition):
    # the same recursion in numpy, one frame at a time: the reference for bits and ties
    f, h = unary.shape
    back = np.zeros((max(f - 1, 0), h), dtype=np.int64)
    acc = unary[0].copy()
    for i in range(f - 1):
        total = acc[:, None] + transition[i]
        back[i] = np.argmin(total, axis=0)
        acc = total[back[i], np.arange(h)] + unary[i + 1]
    path = np.empty(f, dtype=np.int64)
    path[-1] = np.argmin(acc)
    for i in range(f - 2, -1, -1):
        path[i] = back[i, path[i + 1]]
    return path


@pytest.mark.parametrize("seed", range(6))
def test_viterbi_ties_and_infinities_as_argmin(seed):
    rng = np.random.default_rng(seed)
    f, h = int(rng.integers(1, 150)), int(rng.integers(1, 6))
    unary = np.round(rng.uniform(0, 3, (f, h)), 1)  # rounded: many ties
    trans = np.round(rng.uniform(0, 3, (f - 1, h, h)), 1)
    unary[rng.random(unary.shape) < 0.2] = np.inf
    assert np.array_equal(viterbi(unary, trans), _viterbi_by_arrays(unary, trans))


def test_transition_costs_are_capped_and_see_rotation_not_start():
    s = np.array([[1.0, np.exp(1j * np.pi)], [np.exp(0.1j), np.exp(1j * (np.pi + 0.1))]])
    w = np.zeros((2, 2, 3))
    opts = TrackOptions()
    t = transition_costs(s, w, opts)
    assert t[0, 0, 0] == pytest.approx(0.5 * (0.1 / opts.rotation) ** 2)
    assert t[0, 0, 1] == opts.cap and t[0, 1, 0] == opts.cap  # half a turn: the most a step costs
    # smoothness 0: every frame on its own
    err = np.array([[0.2, 0.1], [0.2, 0.1]])
    assert choose(err, s, w, TrackOptions(smoothness=0))[0].tolist() == [1, 1]
    assert choose(err, s, w, None)[0].tolist() == [1, 1]


def five_limbed_sequence(frames=40, seed=2, spread=20.0):
    """A five-limbed body with equal limbs (turned by a fifth of a circle it nearly maps onto
    itself) moving its limbs between three poses while it turns slowly; the target is a lopsided
    character driven by the same limb angles. Returns source keys, frames, target keys, truths and
    true rotations. (Seed 2: the capture before tracking turned 4 of these frames by 70 to 142 deg.)"""
    rng = np.random.default_rng(seed)
    poses = [np.arange(5) * 72.0 + rng.uniform(-spread, spread, 5) for _ in range(3)]
    tgt_len = np.array([1.5, 0.3, 0.9, 0.2, 0.6])
    tgt_w = np.array([0.3, 0.15, 0.25, 0.12, 0.2])

    def source(a):
        return limbs_outline(a * DEG, [0.9] * 5, width=0.22)

    def target(a):
        return limbs_outline(a * DEG, tgt_len, width=tgt_w) * (1 + 0.15j)

    src = [source(p) for p in poses]
    tgt = [[target(p)] for p in poses]
    out, truths, rot = [], [], []
    for i in range(frames):
        u = i / (frames - 1) * 2  # pose 0 -> 1 -> 2
        a = min(int(u), 1)
        f = u - a
        ang = (1 - f) * poses[a] + f * poses[a + 1]
        theta = 25 * DEG * np.sin(2 * np.pi * i / frames)
        s = (1 + 0.2 * np.sin(i / 7)) * np.exp(1j * theta)
        t = complex(3 * i, 0.5 * i)
        z = s * source(ang) + t
        out.append(redraw(z, int(rng.integers(0, z.size)), bool(rng.integers(0, 2))))
        truths.append([s * target(ang) + t])
        rot.append(theta)
    return src, out, tgt, truths, np.array(rot)


def test_near_symmetric_body_keeps_its_rotation_along_the_sequence():
    src, frames, tgt, truths, rot = five_limbed_sequence()
    job = capture_retarget(src, frames, tgt)
    off = np.abs(np.angle(job.fit.scale[:, 0] * np.exp(-1j * rot)))
    assert off.max() < 30 * DEG, np.degrees(off).round(0)
    err = scenario_error(job.result, truths)
    assert err.max() < 2.5 * err.mean() + 0.5


def test_independent_poses_are_fitted_each_on_its_own_untracked():
    # random rotations frame to frame (up to half a turn): not an animation, whose frames move
    # little, so `track: false`; each frame's clear fit is then its own
    from svgretarget.testing import blob_scenario

    sc = blob_scenario(keys=3, frames=16, seed=4)
    frames = [f.outline for f in sc.frames]
    alone = capture_retarget(sc.source_keys, frames, sc.target_keys, options={"multiscale": {"track": False}})
    true_s = np.array([f.scale for f in sc.frames])
    assert np.max(np.abs(alone.fit.scale[:, 0] / true_s - 1)) < 0.01


def _keys(seed, k=3):
    rng = np.random.default_rng(seed)
    base = [(h, rng.uniform(0.03, 0.1), rng.uniform(0, 2 * np.pi)) for h in (2, 3, 5)]
    return [blob([(h, a + rng.uniform(-0.05, 0.05), p + rng.uniform(-0.6, 0.6)) for h, a, p in base],
                 aspect=rng.uniform(0.8, 1.2)) for _ in range(k)]


@settings(max_examples=12, deadline=None)
@given(st.integers(0, 2**16), st.integers(0, 2), st.floats(-np.pi, np.pi), st.floats(0.5, 2.0),
       st.integers(0, 4095), st.booleans())
def test_a_frame_equal_to_a_key_is_fitted_exactly(seed, which, angle, size, start, reverse):
    keys = _keys(seed)
    s = size * np.exp(1j * angle)
    frame = redraw(s * keys[which] + (3 - 2j), start, reverse)
    job = capture_retarget(keys, [frame], [[k] for k in keys], options={"multiscale": {"track": False}})
    fit = job.fit
    one_hot = np.eye(3)[which]
    assert np.allclose(fit.weights[0], one_hot, atol=2e-3), fit.weights[0]
    assert abs(fit.scale[0, 0] / s - 1) < 2e-3
    assert fit.error[0] < 1e-5
    assert scenario_error(job.result, [[s * keys[which] + (3 - 2j)]])[0] < 0.05


def test_a_round_source_keeps_the_keys_orientation():
    # a circle cannot show its rotation; the fit must not invent one (the target is not round)
    circle = blob([], samples=4096)
    oval = blob([(2, 0.15, 0.0)])
    tgt = [[blob([(3, 0.2, 0.3)])], [blob([(3, 0.2, 0.3), (2, 0.1, 0.0)])]]
    frames = [redraw(2 * circle + 5, start) for start in (0, 700, 1900, 3100)]
    job = capture_retarget([circle, oval], frames, tgt)
    assert np.all(np.abs(np.angle(job.fit.scale[:, 0])) < 2 * DEG), np.degrees(np.angle(job.fit.scale[:, 0]))


@pytest.mark.parametrize("seed", [2, 3, 4, 5])
def test_a_basin_missing_from_a_frames_starts_is_bridged_from_its_neighbours(seed):
    # two starts cannot hold all five basins of a five-limbed body: without the neighbours'
    # rotation as a start, 4 to 9 of these frames were turned by a fifth of a circle or more
    src, frames, tgt, _, rot = five_limbed_sequence(seed=seed)
    job = capture_retarget(src, frames, tgt, options={"multiscale": {"starts": 2}})
    off = np.abs(np.angle(job.fit.scale[:, 0] * np.exp(-1j * rot)))
    assert off.max() < 30 * DEG, np.degrees(off).round(0)


def test_missing_readings_carry_each_runs_basins_to_every_frame():
    from svgretarget.core.runs import missing_readings
    from svgretarget.core.track import Neighbours

    # 6 frames turning 5 degrees a frame, a cut after the fourth; two readings 72 degrees apart
    step = np.exp(1j * np.radians(5.0))
    near = Neighbours(np.full(5, step), np.full(5, 0.1), np.array([False, False, False, True, False]))
    theta = np.radians(5.0 * np.arange(6))
    turn = np.stack([theta, theta + np.radians(72)], 1)
    unary = np.zeros((6, 2))
    unary[1, 1] = np.inf  # frame 2 lacks the turned reading
    unary[4:, 1] = np.inf  # the second run never shows it: nothing to carry there
    frames, rot = missing_readings(turn, unary, near)
    assert frames.tolist() == [1]
    assert np.degrees(rot[0]) == pytest.approx(77.0)


def _ellipse(rx, ry, n=600, start=0.0):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False) + start
    return rx * np.cos(t) + 1j * ry * np.sin(t)


def quarter_turn_keys(frames=20, seed=0):
    """Two keys that a quarter turn maps onto each other (a wide and a tall ellipse), frames
    blending them while turning by at most 10 degrees, frame 1 key 1 itself moved; every frame
    reads exactly as "key 1 upright" and as "key 2 turned a quarter". Returns keys, frames and
    each frame's rotation and weight of key 2."""
    rng = np.random.default_rng(seed)
    keys = [_ellipse(60, 30), _ellipse(30, 60)]
    out, rot, mix = [], [], []
    for i in range(frames):
        a = 0.0 if i == 0 else 0.5 - 0.5 * np.cos(np.pi * i / (frames - 1))
        theta = 0.0 if i == 0 else 10 * DEG * np.sin(2.5 * np.pi * i / frames + 0.3)
        z = np.exp(1j * theta) * _ellipse(60 * (1 - a) + 30 * a, 30 * (1 - a) + 60 * a,
                                          int(rng.integers(300, 900)), rng.uniform(0, 6))
        out.append(z + complex(100 + 5 * i, 80 - 2 * i))
        rot.append(theta)
        mix.append(a)
    return keys, out, np.array(rot), np.array(mix)


@pytest.mark.parametrize("stage", ["multiscale", "single", "nearest"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_two_keys_a_quarter_turn_apart_read_in_the_keys_orientation(stage, seed):
    keys, frames, rot, mix = quarter_turn_keys(seed=seed)
    # a target with an eye near the top right: read turned a quarter, it would sit on the side
    body = [_ellipse(64, 34), _ellipse(34, 64)]
    eye = [45 - 15j + 6 * np.exp(2j * np.pi * np.arange(64) / 64), 18 - 50j + 6 * np.exp(2j * np.pi * np.arange(64) / 64)]
    tgt = [[b, e] for b, e in zip(body, eye)]
    job = capture_retarget(keys, frames, tgt, stages=("sample", "register", "fourier", stage, "retarget"))
    turn = np.angle(job.fit.scale[:, 0] * np.exp(-1j * rot))
    assert np.all(np.abs(turn) < 5 * DEG), np.degrees(turn).round(1)
    assert job.fit.weights[0].tolist() == [[1.0, 0.0]] * job.fit.weights.shape[1]
    if stage != "nearest":
        assert np.allclose(job.fit.weights[:, 0, 1], mix, atol=0.05)


def limbed_body(keys=6, frames=60, seed=0, limbs=5, spread=18.0):
    """A near-symmetric body with ``limbs`` limbs spread evenly, each swinging on its own
    schedule, ``keys`` key poses of them, the body turning under 10 degrees a frame; the target
    has one limb more, longer, as its head. Returns source keys, frames, target keys, truths and
    true rotations."""
    rng = np.random.default_rng(seed)
    base = np.arange(limbs) * 360.0 / limbs
    poses = [base + rng.uniform(-spread, spread, limbs) for _ in range(keys)]
    phase = rng.uniform(0, 2 * np.pi, (limbs,))
    rate = rng.uniform(0.5, 1.5, (limbs,))

    def source(a):
        return limbs_outline(a * DEG, [0.9] * limbs, width=0.22)

    def target(a):
        head = a.mean() + 180.0 / limbs
        return limbs_outline(np.append(a, head) * DEG, [0.8] * limbs + [1.4], width=[0.2] * limbs + [0.4])

    src = [source(p) for p in poses]
    tgt = [[target(p)] for p in poses]
    out, truths, rot = [], [], []
    theta = 0.0
    for i in range(frames):
        # each limb's own weights: a smooth path through the key poses, limb by limb
        u = 0.5 + 0.5 * np.sin(2 * np.pi * rate * i / frames * 2 + phase)  # (limbs,)
        pos = u * (keys - 1)
        lo = np.minimum(pos.astype(int), keys - 2)
        f = pos - lo
        ang = np.array([(1 - f[j]) * poses[lo[j]][j] + f[j] * poses[lo[j] + 1][j] for j in range(limbs)])
        theta += 7 * DEG * np.sin(2 * np.pi * i / 37)
        s = (1 + 0.1 * np.sin(i / 9)) * np.exp(1j * theta)
        t = complex(2 * i, -i)
        z = s * source(ang) + t
        out.append(redraw(z, int(rng.integers(0, z.size)), bool(rng.integers(0, 2))))
        truths.append([s * target(ang) + t])
        rot.append(theta)
    return src, out, tgt, truths, np.array(rot)


@pytest.mark.parametrize("seed", [0, 4])
def test_a_five_limbed_body_does_not_jump_between_its_symmetries(seed):
    src, frames, tgt, truths, rot = limbed_body(seed=seed)
    job = capture_retarget(src, frames, tgt)
    fitted = np.unwrap(np.angle(job.fit.scale[:, 0]))
    steps = np.abs(np.diff(fitted))
    assert steps.max() < 20 * DEG, np.degrees(steps).round(0)  # the source turns under 7 deg a frame
    off = np.abs(np.angle(job.fit.scale[:, 0] * np.exp(-1j * rot)))
    assert off.max() < 30 * DEG, np.degrees(off).round(0)


def test_margins_of_frames_on_their_own_are_the_min_marginals_without_transitions():
    from svgretarget.core.track import _frame_margins, margins

    rng = np.random.default_rng(5)
    unary = rng.uniform(0, 3, (30, 5))
    unary[rng.random(unary.shape) < 0.2] = np.inf
    scale = np.exp(1j * rng.uniform(-3, 3, (30, 5)))
    pick = np.argmin(unary, axis=1)
    full = margins(unary, np.zeros((29, 5, 5)), pick, scale)
    alone = _frame_margins(unary, pick, scale)
    assert np.array_equal(np.isinf(full), np.isinf(alone))
    assert np.allclose(full[np.isfinite(full)], alone[np.isfinite(alone)], atol=1e-12)
