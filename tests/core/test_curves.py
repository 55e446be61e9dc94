import numpy as np
import pytest

from svgretarget.core.curves import bezier_points, deviation, evaluate, hermite, segments_for
from svgretarget.core.fourier import contour, descriptors
from svgretarget.testing import blob

Z = 50 * blob([(2, 0.2, 0.3), (3, 0.1, 1.0), (5, 0.04, 0.2)], samples=256)
A = descriptors(Z)


def test_evaluate_hits_the_samples_and_differentiates():
    u = np.arange(256) / 256
    z, dz = evaluate(A, u)
    assert np.allclose(z, Z)
    h = 1e-6
    zp, _ = evaluate(A, u + h)
    zm, _ = evaluate(A, u - h)
    assert np.allclose((zp - zm) / (2 * h), dz, rtol=1e-5, atol=1e-3)


def test_circle_quadrants_by_hand():
    a = descriptors(10 * np.exp(2j * np.pi * np.arange(64) / 64))
    ctrl = hermite(a, 4)
    # end points on the circle, handles along the tangent with length |z'| h / 3 = 2 pi r / 12
    assert np.allclose(ctrl[:, 0], 10 * np.exp(2j * np.pi * np.arange(4) / 4))
    handle = ctrl[0, 1] - ctrl[0, 0]
    assert np.isclose(handle, 1j * 2 * np.pi * 10 / 12)
    # the midpoint of such a quadrant: (P0 + 3 P1 + 3 P2 + P3) / 8, radius 10 (1 + 3 pi / 12) / (2 sqrt 2) ... by value
    mid = np.abs(bezier_points(ctrl, np.array([0.5])))
    expect = abs((10 + 3 * (10 + 1j * 2 * np.pi * 10 / 12) + 3 * (10j + 2 * np.pi * 10 / 12) + 10j) / 8)
    assert np.allclose(mid, expect)


@pytest.mark.parametrize("tol", [1.0, 0.1, 0.01])
def test_segment_count_meets_tolerance(tol):
    s = segments_for(A, tol)
    assert deviation(A, s) <= tol
    dense = contour(A, 4096)
    ctrl = hermite(A, s)
    pts = bezier_points(ctrl, np.linspace(0, 1, 64)).ravel()
    d = np.min(np.abs(pts[:, None] - dense[None, :]), axis=1)
    assert d.max() <= tol + np.abs(np.diff(dense)).max()


def test_batch_shares_one_count():
    batch = np.stack([A, A * 2])
    assert segments_for(batch, 0.1) >= segments_for(A, 0.1)


# --- knots at the artist's nodes (drawn_knots, plan, fit) ---------------------------------------

from svgretarget.core.contour import resample  # noqa: E402
from svgretarget.core.curves import drawn_knots, even_knots, fit, plan  # noqa: E402
from svgretarget.io.pathdata import polylines  # noqa: E402
from svgretarget.stages.sample import _node_params  # noqa: E402

N = 256


def _key(d: str):
    """One key's samples and its nodes' parameters, as the sample stage makes them."""
    (z, closed, nodes), = polylines(d, nodes=True)
    u, turn = _node_params(z, z, closed, nodes)
    return resample(z, N), (u, turn)


def _handles_turn(ctrl: np.ndarray) -> np.ndarray:
    """Angle (degrees) at each node between the incoming and the outgoing handle."""
    into = ctrl[:, 3] - ctrl[:, 2]
    out = np.roll(ctrl[:, 1] - ctrl[:, 0], -1)
    return np.degrees(np.abs(np.angle(out * np.conj(into))))


# a square of side 100 whose sides bulge out (each a cubic): four corners, four nodes
CORNERS = np.array([0, 100, 100 + 100j, 100j])
BULGED = ("M 0,0 C 30,-12 70,-12 100,0 C 112,30 112,70 100,100 C 70,112 30,112 0,100 "
          "C -12,70 -12,30 0,0 Z")


def test_rounded_sides_keep_their_corners_as_cusps():
    z, nodes = _key(BULGED)
    a = descriptors(z)
    knots = plan(a[None], drawn_knots([nodes], [0.0], N, 25.0), 0.1)
    ctrl, dev = fit(a[None], knots)
    assert dev.max() <= 0.1
    assert knots.u.size <= 1.5 * 4
    # cusp exactly at the drawn corners (u of the nodes), smooth nodes everywhere else
    assert np.allclose(knots.u[knots.cusp], nodes[0])
    assert knots.cusp.sum() == 4
    at = ctrl[0, knots.cusp, 0]
    assert np.max(np.min(np.abs(at[:, None] - CORNERS[None]), axis=1)) < 1.0  # the band limit rounds by < 1 %
    turn = _handles_turn(ctrl[0])  # node i + 1 is between segments i and i + 1
    cusp_next = np.roll(knots.cusp, -1)
    # the corners turn as drawn: between (12, -30) into (0, 0) and (30, -12) out of it, 46.4 deg
    assert np.allclose(turn[cusp_next], np.degrees(np.arctan2(30, 12) - np.arctan2(12, 30)), atol=1.0)
    assert np.all(turn[~cusp_next] < 1e-6)  # G1 at the smooth nodes


def test_ellipse_nodes_are_all_smooth():
    k = 0.5523 * np.array([60, 45])  # four quarters, as Inkscape draws an ellipse
    d = (f"M 60,0 C 60,{k[1]} {k[0]},45 0,45 C {-k[0]},45 -60,{k[1]} -60,0 "
         f"C -60,{-k[1]} {-k[0]},-45 0,-45 C {k[0]},-45 60,{-k[1]} 60,0 Z")
    z, nodes = _key(d)
    a = descriptors(z)
    knots = plan(a[None], drawn_knots([nodes], [0.0], N, 25.0), 0.1)
    ctrl, dev = fit(a[None], knots)
    assert dev.max() <= 0.1 and knots.u.size <= 6
    assert not knots.cusp.any() and knots.letters == "s" * knots.u.size
    assert np.all(_handles_turn(ctrl[0]) < 1e-6)


def test_plan_splits_until_within_tolerance_for_every_frame():
    batch = np.stack([A, A * 1.5, np.conj(A[::-1])])  # three shapes, one knot set
    start = even_knots(4)
    knots = plan(batch, start, 0.05)
    _, dev = fit(batch, knots)
    assert dev.max() <= 0.05 < fit(batch, start)[1].max()
    assert set(start.u) <= set(knots.u)


def test_keys_nodes_are_averaged_in_the_registered_parametrisation():
    u = np.array([0.0, 0.25, 0.5, 0.75])
    turn = np.array([90.0, 0.0, 0.0, 0.0])
    # the second key was drawn from another start and registered by a shift of 8 samples
    other = (np.roll(u, 1) + 0.02 + 8 / N) % 1.0, np.roll(turn, 1)
    knots = drawn_knots([(u, turn), other], [0.0, 8.0], N, 25.0)
    assert np.allclose(knots.u, u + 0.01)
    assert knots.letters == "csss"
    # keys whose nodes do not pair take the first key's
    odd = drawn_knots([(u, turn), (u[:3], turn[:3])], [0.0, 0.0], N, 25.0)
    assert np.allclose(odd.u, u)


def test_open_path_knots_mirror_about_the_turn_back():
    knots = plan(A[None], even_knots(4, is_open=True), 0.1)
    assert knots.open and 0.0 in knots.u and 0.5 in knots.u
    assert np.allclose(np.sort((1.0 - knots.u) % 1.0), knots.u)
    assert knots.cusp[knots.u == 0.0].all() and knots.cusp[knots.u == 0.5].all()


def test_nearest_without_the_tangent_moves_the_parameters_alike():
    from svgretarget.core.curves import _nearest

    rng = np.random.default_rng(3)
    ctrl = rng.normal(size=(2, 2, 5, 4))  # x and y of 2 frames' 5 Béziers
    z = rng.normal(size=(2, 7, 2, 5))  # 7 samples of each
    tau = rng.uniform(size=(7, 2, 5))
    t1, tangent, off1 = _nearest(ctrl, z, tau)
    t2, none, off2 = _nearest(ctrl, z, tau, tangent=False)
    assert none is None and np.array_equal(t1, t2) and np.array_equal(off1, off2)
    assert np.allclose(np.hypot(*tangent), 1)


def test_first_fit_is_the_least_squares_of_the_handles():
    """Without a refit the handles are the ridge least squares of the samples, the smooth ends'
    handles along their tangent: by hand, segment by segment, in complex arithmetic."""
    from svgretarget.core.curves import _knots

    knots = _knots(np.arange(5) / 5, np.array([True, False, False, True, False]), False)  # every kind of segment
    ctrl, _ = fit(A, knots, reparametrise=0)
    u = knots.u
    zk, dzk = evaluate(A, u)
    for i in range(u.size):
        j = (i + 1) % u.size
        h = (u[j] - u[i]) % 1.0
        s = np.flatnonzero((np.arange(N) / N - u[i]) % 1.0 < h)
        tau = ((s / N - u[i]) % 1.0) / h
        b0, b1, b2, b3 = (1 - tau) ** 3, 3 * tau * (1 - tau) ** 2, 3 * tau**2 * (1 - tau), tau**3
        t0, t3 = dzk[i] / abs(dzk[i]), dzk[j] / abs(dzk[j])
        y = Z[s] - (b0 + b1) * zk[i] - (b2 + b3) * zk[j]
        # columns of the real coordinates a, b, c, d: P1 = P0 + t0 (a + ib), P2 = P3 - t3 (c + id)
        cols = np.stack([b1 * t0, 1j * b1 * t0, -b2 * t3, -1j * b2 * t3], axis=1)
        free = [True, knots.cusp[i], True, knots.cusp[j]]  # a smooth end has no b (d)
        lam = 1e-4 * (np.sum(b1**2) + np.sum(b2**2)) / 2 + 1e-12
        hermite = np.array([abs(dzk[i]) * h / 3, 0, abs(dzk[j]) * h / 3, 0])[free]
        design = np.vstack([cols[:, free].real, cols[:, free].imag, np.sqrt(lam) * np.eye(sum(free))])
        x = np.zeros(4)
        x[free] = np.linalg.lstsq(design, np.concatenate([y.real, y.imag, np.sqrt(lam) * hermite]), rcond=None)[0]
        assert x[0] > 0 and x[2] > 0  # no handle turned back: fit's clamp does not apply
        assert np.allclose(ctrl[i, 1], zk[i] + t0 * (x[0] + 1j * x[1]), rtol=0, atol=1e-9)
        assert np.allclose(ctrl[i, 2], zk[j] - t3 * (x[2] + 1j * x[3]), rtol=0, atol=1e-9)
