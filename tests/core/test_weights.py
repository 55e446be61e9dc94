"""Ground truth by construction: frames are known blends of known keys under known similarities."""

import numpy as np
import pytest

from svgretarget.api import capture_retarget
from svgretarget.core.bands import band_index, default_band_edges
from svgretarget.core.options import WeightOptions
from svgretarget.testing import blob_scenario, redraw, scenario_error

#: Exact blends in arc-length correspondence are the construction re-parametrisation is for (the
#: default leaves it off: on real interpolations it doubled the error, docs/benchmarks.md); the
#: tests that ask these cases for their exact answer turn it on.
# blob_scenario's frames are independent poses (rotations anywhere): not tracked as a sequence
BLENDS = {"multiscale": {"reparametrise": 2, "track": False}}


def test_band_edges_cover_every_frequency_once():
    edges = default_band_edges(256)
    assert edges[:4] == (1, 2, 4, 8) and edges[-1] == 128
    idx = band_index(256, edges)
    assert idx[0] == -1
    assert set(idx[1:]) == set(range(len(edges)))
    assert idx[1] == idx[-1] == 0  # +1 and -1 share the coarsest band


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("keys", [3, 5])
def test_capture_recovers_weights_and_similarity(seed, keys):
    sc = blob_scenario(keys=keys, frames=10, seed=seed)
    rng = np.random.default_rng(seed)
    frames = [redraw(f.outline, int(rng.integers(0, 4096)), bool(rng.integers(0, 2))) for f in sc.frames]
    job = capture_retarget(sc.source_keys, frames, sc.target_keys, options=BLENDS)
    fit = job.fit
    true_s = np.array([f.scale for f in sc.frames])
    true_w = np.array([f.weights for f in sc.frames])
    assert np.max(np.abs(fit.scale[:, 0] / true_s - 1)) < 0.01
    coarse = fit.weights[:, 0]
    assert np.max(np.abs(coarse - true_w)) < 0.08
    err = scenario_error(job.result, sc.truths)
    assert err.mean() < 0.3 and err.max() < 0.6


@pytest.mark.parametrize("method", ["single", "multiscale"])
def test_default_beats_nearest_on_blends(method):
    sc = blob_scenario(keys=3, frames=10, seed=3)
    frames = [f.outline for f in sc.frames]
    near = capture_retarget(sc.source_keys, frames, sc.target_keys,
                            stages=("sample", "register", "fourier", "nearest", "retarget"))
    ours = capture_retarget(sc.source_keys, frames, sc.target_keys,
                            stages=("sample", "register", "fourier", method, "retarget"))
    assert scenario_error(ours.result, sc.truths).mean() < 0.5 * scenario_error(near.result, sc.truths).mean()


def test_identity_retarget_reproduces_the_source_frames():
    # target = source: the output must be the frames themselves
    sc = blob_scenario(keys=3, frames=6, seed=4)
    frames = [f.outline for f in sc.frames]
    job = capture_retarget(sc.source_keys, frames, sc.source_keys, options={"multiscale": {"track": False}})
    err = scenario_error(job.result, [[f] for f in frames])
    assert err.max() < 0.1


def test_per_key_form_and_constraints_run():
    sc = blob_scenario(keys=4, frames=5, seed=5)
    frames = [f.outline for f in sc.frames]
    job = capture_retarget(sc.source_keys, frames, sc.target_keys,
                           options={"multiscale": {"joint": False, "J": 2, "nonneg": True}})
    w = job.fit.weights
    assert np.allclose(w.sum(-1), 1)
    assert np.all(w >= 0) and np.all((w > 0).sum(-1) <= 2)
    assert WeightOptions().method == "multiscale"


@pytest.mark.parametrize("seed", [0, 1])
def test_multi_part_source_is_captured_as_a_whole(seed):
    # a body whose eye and patch move between keys: the weights must explain the parts' moves
    sc = blob_scenario(keys=3, frames=8, seed=seed, parts=3, source_parts=3)
    rng = np.random.default_rng(seed)
    frames = [[redraw(z, int(rng.integers(0, 4096)), bool(rng.integers(0, 2))) for z in f.outline]
              for f in sc.frames]
    job = capture_retarget(sc.source_keys, frames, sc.target_keys, options=BLENDS)
    assert job.fit.part_shift.shape == (8, 3)
    true_w = np.array([f.weights for f in sc.frames])
    assert np.max(np.abs(job.fit.weights[:, 0] - true_w)) < 0.08
    err = scenario_error(job.result, sc.truths)
    assert err.mean() < 0.3, err


def test_more_target_parts_than_source_all_move():
    sc = blob_scenario(keys=3, frames=6, seed=8, parts=4)
    job = capture_retarget(sc.source_keys, [f.outline for f in sc.frames], sc.target_keys, options=BLENDS)
    assert job.result.shape[1] == 4
    from svgretarget.core.metrics import bbox_diagonal, chamfer

    for p in range(4):
        # each part's error, as a percentage of the whole character's diagonal
        err = [100 * chamfer(r[p], t[p]) / bbox_diagonal(np.concatenate(t)) for r, t in zip(job.result, sc.truths)]
        assert max(err) < 0.3, (p, err)


def test_bbox_start_and_quadprog_constraints_in_the_joint_form():
    sc = blob_scenario(keys=3, frames=8, seed=2)
    frames = [f.outline for f in sc.frames]
    job = capture_retarget(sc.source_keys, frames, sc.target_keys,
                           stages=("sample", "register", "bbox", "multiscale", "retarget"))
    assert scenario_error(job.result, sc.truths).mean() < 0.2
    job = capture_retarget(sc.source_keys, frames, sc.target_keys,
                           options={"multiscale": {"J": 2, "nonneg": True, "solver": "quadprog"}})
    w = job.fit.weights
    assert np.all(w >= 0) and np.all((w > 1e-12).sum(-1) <= 2) and np.allclose(w.sum(-1), 1)
    assert scenario_error(job.result, sc.truths).mean() < 1.0


@pytest.mark.parametrize("method", ["single", "multiscale"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_shared_band_maps_equal_the_general_solver(method, seed):
    # the joint form's fast path (one affine map per band) against support enumeration per frame
    from svgretarget.core.bands import _solve_bands

    rng = np.random.default_rng(seed)
    k, nb, f = 5, 4, 7
    x = rng.normal(size=(nb, k, 9))
    g = np.einsum("bkm,bjm->bkj", x, x)
    a = rng.normal(size=(f, nb, k))
    opts = WeightOptions(regularize=0.3)
    growth = np.array([1.0, 2.0, 4.0, 8.0])
    fast = _solve_bands(np.broadcast_to(g, (f,) + g.shape), a, opts, method, growth)
    general = _solve_bands(np.array(np.broadcast_to(g, (f,) + g.shape)), a, opts, method, growth)
    assert np.allclose(fast, general, atol=1e-9)
    assert np.allclose(fast.sum(-1), 1.0)


def _noisy_frames(sc, sigma, seed):
    rng = np.random.default_rng(seed)
    return [f.outline + sigma * abs(f.scale) * (rng.normal(size=f.outline.size) + 1j * rng.normal(size=f.outline.size))
            for f in sc.frames]


def test_band_shrinkage_helps_on_noise_and_leaves_clean_blends_alone():
    # the setting the band-evidence step was measured in (respacing, now the default, removes
    # most of the noise it fights: docs/method.md)
    stages = ("sample", "register", "fourier", "multiscale", "retarget")

    def error(sc, frames, shrink):
        job = capture_retarget(sc.source_keys, frames, sc.target_keys, stages,
                               {"multiscale": {"shrink": shrink, "reparametrise": 2, "cutoff": 32, "respace": False,
                                              "track": False}})
        return scenario_error(job.result, sc.truths)

    sc = blob_scenario(keys=5, frames=12, seed=2)
    noisy = _noisy_frames(sc, 0.01, 5)
    # noise: the fine bands' own weights mostly fit it; shrunk toward the coarser bands they do not
    assert error(sc, noisy, 200.0).mean() < 0.85 * error(sc, noisy, 0.0).mean()
    clean = [f.outline for f in sc.frames]
    # exact blends: the finest band leaves almost nothing, so nothing is shrunk
    assert abs(error(sc, clean, 200.0).mean() - error(sc, clean, 0.0).mean()) < 1e-3


def test_shrink_factor_keeps_strong_bands_and_drops_noise_level_ones():
    from svgretarget.core.bands import shrink_bands

    rng = np.random.default_rng(0)
    f, nb, k, eq = 4, 3, 4, 100
    g = np.stack([np.eye(k) * 50.0] * nb)
    w = np.tile(np.full(k, 0.25), (f, nb, 1))
    w[:, 1] += np.array([0.2, -0.2, 0.1, -0.1])  # band 1 departs strongly
    w[:, 2] = w[:, 1] + 1e-4 * np.array([1.0, -1.0, 0.0, 0.0])  # band 2 barely
    a = rng.normal(size=(f, nb, k))
    sigma2 = 1e-4
    rss_top = sigma2 * (eq - (k - 1))
    energy = np.zeros((f, nb))
    energy[:, -1] = rss_top + 2 * np.einsum("fk,fk->f", a[:, -1], w[:, -1]) - np.einsum(
        "fk,kj,fj->f", w[:, -1], g[-1], w[:, -1])
    out = shrink_bands(w, a, g, energy, eq, 200.0)
    gain1 = 50.0 * np.sum((w[0, 1] - w[0, 0]) ** 2)
    assert np.allclose(out[:, 1] - out[:, 0], (1 - 200 * sigma2 * (k - 1) / gain1) * (w[:, 1] - w[:, 0]))
    assert np.allclose(out[:, 2], out[:, 1])  # a departure below the noise is let go
    assert np.allclose(out.sum(-1), 1.0)
    assert np.array_equal(shrink_bands(w, a, g, energy, eq, 0.0), w)


def test_distinct_starts_greedy_by_rank():
    # each frame takes, in rank order, the candidates at least `apart` from those it took, then
    # the best of the rest: against that rule written out frame by frame
    from svgretarget.core.weights import distinct_starts

    rng = np.random.default_rng(5)
    f, c, count, apart = 40, 12, 4, np.radians(20.0)
    scale = np.exp(1j * rng.choice([0.0, 0.1, 0.2, 2.0, 2.1, 3.0], size=(f, c)))
    order = np.argsort(rng.random((f, c)), axis=1)
    got = distinct_starts(order, scale, count, apart)
    for i in range(f):
        turn = np.angle(scale[i, order[i]])
        take = []
        for j in range(c):
            if len(take) < count and all(abs(np.angle(np.exp(1j * (turn[t] - turn[j])))) >= apart for t in take):
                take.append(j)
        take += [j for j in range(c) if j not in take][:count - len(take)]
        assert got[i].tolist() == order[i, sorted(take)].tolist()
