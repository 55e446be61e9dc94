"""bench/cases.py builds what it says: at a key's weights, the truth is that target key under the
frame's similarity, and the frame is that source key (redrawn). No network: font cases are
checked only when the fonts are already cached."""

import importlib.util
import pathlib
import sys

import numpy as np
import pytest

from svgretarget.core.metrics import chamfer_percent

BENCH = pathlib.Path(__file__).resolve().parents[1] / "bench"


def _cases():
    spec = importlib.util.spec_from_file_location("bench_cases", BENCH / "cases.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("bench_cases", mod)  # dataclasses look their module up there
    spec.loader.exec_module(mod)
    return mod


def _check_keys(case, keys):
    sc = case.scenario
    assert len(sc.frames) == keys
    for i, (f, truth) in enumerate(zip(sc.frames, sc.truths)):
        np.testing.assert_allclose(truth[0], f.scale * sc.target_keys[i][0] + f.translation, atol=1e-9)
        assert chamfer_percent(f.outline, f.scale * sc.source_keys[i] + f.translation) < 0.05  # a redraw at 300+ points: chords
        assert case.rotation[i] == pytest.approx(np.angle(f.scale))


def test_uneven_truth_at_a_key_is_that_target_key():
    cases = _cases()
    case = cases.uneven_case("t", "tune", 5, keys=3, weights=np.eye(3))
    _check_keys(case, 3)
    # the keys are spaced unevenly: their points are not equally spaced in arc length
    gaps = np.abs(np.diff(case.scenario.source_keys[0]))
    assert gaps.max() > 2 * gaps.min()


def test_articulated_truth_at_a_key_is_that_target_key():
    _check_keys(_cases().articulated_case("t", "tune", 5, keys=3, weights=np.eye(3)), 3)


def test_font_truth_at_a_key_is_that_target_key():
    cases = _cases()
    if not all(cases.font_file(p) for p in ("roboto-flex",)):
        pytest.skip("fonts not cached in bench/.cache (python bench/tracking.py fetches them)")
    pytest.importorskip("fontTools")
    pytest.importorskip("brotli")
    corners = [[0, 0], [1, 0], [0, 1], [1, 1]]
    _check_keys(cases.font_case("t", "tune", ("roboto-flex", "S"), ("roboto-flex", "Z"), 3, positions=corners), 4)
