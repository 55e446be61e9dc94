import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from svgretarget.core.qp import solve_weights


def _problem(seed, k, b=6):
    rng = np.random.default_rng(seed)
    a_mat = rng.normal(size=(b, 12, k))
    y = rng.normal(size=(b, 12))
    g = np.einsum("bri,brj->bij", a_mat, a_mat)
    a = np.einsum("bri,br->bi", a_mat, y)
    return g, a


def _objective(g, a, w):
    return 0.5 * np.einsum("bi,bij,bj->b", w, g, w) - np.einsum("bi,bi->b", a, w)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), k=st.integers(2, 6), j=st.integers(1, 6), nonneg=st.booleans())
def test_enumeration_equals_quadprog(seed, k, j, nonneg):
    g, a = _problem(seed, k)
    w1 = solve_weights(g, a, j, nonneg, solver="enumerate")
    w2 = solve_weights(g, a, j, nonneg, solver="quadprog")
    assert np.allclose(w1.sum(1), 1.0)
    assert np.all((np.abs(w1) > 1e-9).sum(1) <= min(j, k))
    if nonneg:
        assert np.all(w1 >= 0)
    # same optimum (the argmin may differ only where two supports tie)
    assert np.allclose(_objective(g, a, w1), _objective(g, a, w2), rtol=1e-6, atol=1e-8)


def test_recovers_exact_weights():
    rng = np.random.default_rng(1)
    keys = rng.normal(size=(40, 4))
    w_true = np.array([0.5, 0.2, 0.0, 0.3])
    y = keys @ w_true
    g = (keys.T @ keys)[None]
    a = (keys.T @ y)[None]
    for solver in ("enumerate", "quadprog"):
        w = solve_weights(g, a, solver=solver)
        assert np.allclose(w[0], w_true, atol=1e-6)
        w = solve_weights(g, a, max_keys=3, nonneg=True, solver=solver)
        assert np.allclose(w[0], w_true, atol=1e-6)


def test_unknown_solver():
    g, a = _problem(0, 3)
    with pytest.raises(ValueError):
        solve_weights(g, a, solver="nope")


@pytest.mark.parametrize("k", [2, 3, 4, 6, 8])
def test_trust_region_active_set_equals_exact_enumeration(k):
    # w >= lower by the active-set rounds, against the exact simplex solver after substitution
    from svgretarget.core.qp import within_bound

    rng = np.random.default_rng(k)
    x = rng.normal(size=(500, k, k + 2))
    g = np.einsum("bij,bkj->bik", x, x)
    a = 3 * rng.normal(size=(500, k))
    free = solve_weights(g, a)
    lower = -0.3
    c = 1 - k * lower
    exact = c * solve_weights(g, (a - lower * g.sum(-1)) / c, nonneg=True) + lower
    out_of_bounds = np.any(free < lower, axis=1)
    assert 0.2 < out_of_bounds.mean() < 1.0  # both kinds of row are exercised
    got = within_bound(g, a, free, lower)
    assert np.allclose(got, np.where(out_of_bounds[:, None], exact, free), atol=1e-9)
    assert np.all(got >= lower - 1e-12) and np.allclose(got.sum(1), 1.0)


def _shared_problems(seed: int, k: int, count: int):
    """One (K, K) Gram matrix shared by ``count`` problems: ``(g, a, free)``, ``free`` their
    solutions without the bound."""
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(k, k + 2))
    g = x @ x.T
    a = 3 * rng.normal(size=(count, k))
    return g, a, solve_weights(np.broadcast_to(g, (count, k, k)), a)


def test_trust_region_with_one_shared_gram_matrix():
    # (K, K) for all problems, a broadcast of it, and one copy per problem: the same bits
    from svgretarget.core.qp import within_bound

    g, a, free = _shared_problems(7, 6, 300)
    got = within_bound(g, a, free, -0.25)
    assert np.any(got != free)
    assert np.array_equal(got, within_bound(np.broadcast_to(g, (300, 6, 6)), a, free, -0.25))
    assert np.array_equal(got, within_bound(np.repeat(g[None], 300, 0), a, free, -0.25))


@pytest.mark.parametrize("shared", [True, False])
def test_trust_region_warm_start_gives_the_cold_solution(shared):
    # held sets guessed from a nearby problem's solution, a wrong guess, an empty one: the
    # active-set rounds end on the same (unique) active set, so on the same bits
    from svgretarget.core.qp import within_bound

    rng = np.random.default_rng(11)
    k, b, lower = 6, 400, -0.25
    x = rng.normal(size=(k, k + 2))
    g = x @ x.T if shared else np.einsum("ij,kj->ik", x, x) + np.zeros((b, 1, 1))
    a = 3 * rng.normal(size=(b, k))
    gg = np.broadcast_to(g, (b, k, k)) if shared else g
    free = solve_weights(gg, a)
    cold = within_bound(g, a, free, lower)
    near = a + 0.05 * rng.normal(size=a.shape)  # the next alternation's problem, say
    warm_from = within_bound(g, near, solve_weights(gg, near), lower) <= lower
    for start in (warm_from, rng.random((b, k)) < 0.3, np.zeros((b, k), dtype=bool), cold <= lower):
        assert np.array_equal(within_bound(g, a, free, lower, start=start), cold)


def test_trust_region_system_computed_once_is_the_same():
    # bound_system's ridge and KKT matrix, passed in, are those within_bound derives itself
    from svgretarget.core.qp import bound_system, within_bound

    g, a, free = _shared_problems(5, 5, 200)
    gb, kkt = bound_system(g)
    assert gb.shape == (5, 5) and kkt.shape == (6, 6) and np.array_equal(kkt[:5, :5], gb)
    assert np.array_equal(kkt[5], [1, 1, 1, 1, 1, 0]) and np.array_equal(kkt[:, 5], [1, 1, 1, 1, 1, 0])
    assert np.array_equal(within_bound(g, a, free, -0.2, system=(gb, kkt)), within_bound(g, a, free, -0.2))
