"""Redrawing the source frames must not change the output; moving them must move it alike."""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from svgretarget.api import capture_retarget
from svgretarget.core.contour import resample
from svgretarget.core.metrics import chamfer_percent
from svgretarget.io.geometry import path_to_polylines
from svgretarget.testing import bezier_path_data, blob_scenario, polyline_path_data, redraw

SC = blob_scenario(keys=3, frames=4, seed=11)
BASE = capture_retarget(SC.source_keys, [f.outline for f in SC.frames], SC.target_keys).result


def _change(result, reference=BASE):
    return max(chamfer_percent(r[0], b[0]) for r, b in zip(result, reference))


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(start=st.integers(0, 4095), reverse=st.booleans(), points=st.integers(300, 5000))
def test_redrawing_frames_does_not_change_output(start, reverse, points):
    frames = [resample(redraw(f.outline, start, reverse), points) for f in SC.frames]
    out = capture_retarget(SC.source_keys, frames, SC.target_keys).result
    assert _change(out) < 0.25


def test_beziers_instead_of_polyline():
    bez = [path_to_polylines(bezier_path_data(f.outline, 64, 6))[0][0] for f in SC.frames]
    poly = [path_to_polylines(polyline_path_data(resample(f.outline, 400), 6))[0][0] for f in SC.frames]
    a = capture_retarget(SC.source_keys, bez, SC.target_keys).result
    b = capture_retarget(SC.source_keys, poly, SC.target_keys).result
    assert _change(a, b) < 0.25


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(angle=st.floats(-np.pi, np.pi), scale=st.floats(0.3, 3.0),
       tx=st.floats(-50, 50), ty=st.floats(-50, 50))
def test_similarity_of_frames_moves_output_alike(angle, scale, tx, ty):
    s = scale * np.exp(1j * angle)
    t = complex(tx, ty)
    frames = [s * f.outline + t for f in SC.frames]
    out = capture_retarget(SC.source_keys, frames, SC.target_keys).result
    moved = s * BASE + t
    assert _change(out, moved) < 0.25


def test_rotation_by_40_degrees_rotates_output():
    s = np.exp(1j * np.radians(40))
    frames = [s * f.outline for f in SC.frames]
    job = capture_retarget(SC.source_keys, frames, SC.target_keys)
    base = capture_retarget(SC.source_keys, [f.outline for f in SC.frames], SC.target_keys)
    turn = np.angle(job.fit.scale[:, 0] / base.fit.scale[:, 0])
    assert np.allclose(np.degrees(turn), 40, atol=0.1)
    assert _change(job.result, s * BASE) < 0.25
