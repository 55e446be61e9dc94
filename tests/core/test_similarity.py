import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from svgretarget.core.contour import resample
from svgretarget.core.fourier import descriptors
from svgretarget.core.similarity import bbox_similarity, fourier_similarity
from svgretarget.testing import blob, redraw

KEY = blob([(2, 0.15, 0.2), (3, 0.12, 1.1)])


@pytest.mark.parametrize("angle", [0.0, 0.7, -2.5, 3.0])
@pytest.mark.parametrize("start", [0, 1000, 2900])
def test_fourier_similarity_recovers_known_motion(angle, start):
    s = 1.7 * np.exp(1j * angle)
    t = 3 - 2j
    frame = redraw(s * KEY + t, start=start)
    fit = fourier_similarity(descriptors(resample(frame, 256))[None], descriptors(resample(KEY, 256))[None])
    assert abs(fit.scale[0, 0] - s) < 1e-3 * abs(s)
    assert abs(fit.translation[0, 0] - t) < 1e-3
    # the start point moved by start/4096 of a turn, i.e. 256*start/4096 samples
    expect = (256 * start / 4096 + 128) % 256 - 128
    assert abs(fit.shift[0, 0] - expect) < 0.05
    assert fit.residual[0, 0] < 1e-6


def test_fourier_similarity_candidates_are_key_major():
    frame = descriptors(resample(KEY * 1j, 128))[None]
    keys = descriptors(np.stack([resample(KEY, 128), resample(KEY * 0.5, 128)]))
    fit = fourier_similarity(frame, keys, candidates=3)
    assert fit.scale.shape == (1, 6)
    best = fit.best_per_key()
    assert np.allclose(best.scale[0], [1j, 2j], atol=1e-3)


@pytest.mark.parametrize("angle", [0.0, 0.5, -1.2])
def test_bbox_similarity_recovers_rotation_and_scale(angle):
    s = 0.8 * np.exp(1j * angle)
    frame = redraw(s * KEY + (10 + 4j), start=700)
    fit = bbox_similarity(descriptors(resample(frame, 256))[None], descriptors(resample(KEY, 256))[None])
    assert abs(fit.scale[0, 0] - s) < 0.02
    assert fit.residual[0, 0] < 1e-3


@settings(max_examples=30, deadline=None)
@given(m=st.floats(-40, 40), off=st.floats(-0.45, 0.45), turn=st.floats(-3, 3))
def test_local_refit_moves_to_the_true_shift_and_scale(m, off, turn):
    # from a start within half a sample, one Newton step lands on the shift and the scale
    from svgretarget.core.fourier import descriptors, shift
    from svgretarget.core.similarity import local_similarity
    from svgretarget.testing import blob

    a = descriptors(blob([(2, 0.2, 0.3), (3, 0.1, 1.0)], samples=128))
    s_true = 0.7 * np.exp(1j * turn)
    frame = s_true * shift(a, m)
    frame[0] += 3 - 2j  # a translation moves the mean alone
    s, found = local_similarity(frame[None], a[None], np.array([m + off]))
    assert abs(found[0] - m) < 0.01
    assert abs(s[0] / s_true - 1) < 1e-4
