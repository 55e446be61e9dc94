"""How the path-data reader uses svgpathtools: its segments sampled in numpy must lie on the curves
svgpathtools itself evaluates (``Segment.point``), on random valid path data; and what svgpathtools
reads (or refuses) comes out as our subpaths and our one-line errors."""

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, reject, settings
from hypothesis import strategies as st

from svgretarget.core.metrics import chamfer
from svgretarget.io.pathdata import parse, polylines

num = st.integers(-50, 50).map(float)
pos = st.integers(1, 30).map(float)


@st.composite
def path_data(draw):
    parts = [f"M{draw(num)},{draw(num)}"]
    for _ in range(draw(st.integers(1, 8))):
        c = draw(st.sampled_from("LlHhVvCcSsQqTtAa"))
        if c in "Ll":
            parts.append(f"{c}{draw(num)},{draw(num)}")
        elif c in "HhVv":
            parts.append(f"{c}{draw(num)}")
        elif c in "Cc":
            parts.append(f"{c}" + " ".join(f"{draw(num)},{draw(num)}" for _ in range(3)))
        elif c in "SsQq":
            parts.append(f"{c}" + " ".join(f"{draw(num)},{draw(num)}" for _ in range(2)))
        elif c in "Tt":
            parts.append(f"{c}{draw(num)},{draw(num)}")
        else:
            parts.append(f"{c}{draw(pos)},{draw(pos)} {draw(st.integers(0, 90))} {draw(st.integers(0, 1))} "
                         f"{draw(st.integers(0, 1))} {draw(num)},{draw(num)}")
    if draw(st.booleans()):
        parts.append("Z")
    return " ".join(parts)


def oracle(d):
    import warnings

    from svgpathtools import parse_path

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = []
        try:
            path = parse_path(d)
        except AssertionError:  # svgpathtools asserts on an arc whose ends coincide (SVG omits it)
            reject()
        for sub in path.continuous_subpaths():
            pts = np.concatenate([np.asarray(seg.point(np.linspace(0, 1, 200))) for seg in sub])
            out.append(pts)
        return out


@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
@given(path_data())
# an arc whose ends are a unit apart but that runs almost a whole ellipse: its samples must follow
# its length, not its chord
@example("M0.0,0.0 H0.0 C0.0,0.0 18.0,0.0 0.0,0.0 S0.0,0.0 0.0,0.0 L-12.0,12.0 A6.0,2.0 0 1 0 -12.0,11.0 L11.0,0.0")
def test_matches_svgpathtools(d):
    ref = oracle(d)  # first: it rejects what svgpathtools cannot read (we refuse it too)
    ours = polylines(d)
    ours = [z for z, _ in ours if np.ptp(np.abs(z - z[0])) > 1e-9]
    ref = [z for z in ref if np.ptp(np.abs(z - z[0])) > 1e-9]
    assert len(ours) == len(ref)
    for a, b in zip(ours, ref):
        size = max(1.0, float(np.ptp(b.real) + np.ptp(b.imag)))
        # both sampled densely; only the sampling may differ
        assert chamfer(np.concatenate([a, a[:1]]), b, 512) < 2e-3 * size


def test_smooth_commands_reflect_the_previous_control_point():
    (segs, closed), = parse("M0,0 C0,10 10,10 10,0 S20,-10 20,0")
    assert not closed
    assert segs[1][1][1] == complex(10, -10)  # reflection of (10, 10) about (10, 0)
    (segs, _), = parse("M0,0 Q5,5 10,0 T20,0")
    assert segs[1][1][1] == complex(15, -5)


def test_arc_flags_without_separators():
    # issue 12, fault 1: "1090 0" is large-arc 1, sweep 0, then x=90, y=0 (Adwaita writes it)
    (z, closed), = polylines("M10 50a40 40 0 1090 0z")
    assert closed
    (segs, _), = parse("M10 50a40 40 0 1090 0z")
    assert segs[0][0] == "A" and segs[0][1][1] == complex(100, 50)
    assert segs[0][1][2][3:] == (True, False)
    # the large arc of a 45-radius circle (radii scaled up to reach the end, F.6.6) runs below
    assert np.isclose(z.imag.max(), 95, atol=0.05) and np.isclose(z.imag.min(), 50)


@pytest.mark.parametrize("d, sizes", [
    # a subpath that starts where the last one ended is a subpath of its own
    ("M0,0 L10,0 L10,10 Z M0,0 L-10,0 L-10,-10 Z", [(3, True), (3, True)]),
    # commands after a Z start a new subpath at the closed one's start; a lone moveto draws nothing
    ("M0,0 L10,0 L10,10 Z L5,5 L0,5 Z m1,1 M3,3 l1,0 l0,1z", [(3, True), (3, True), (3, True)]),
    # a relative moveto after a Z is relative to the closed subpath's start
    ("M1,1 m1,1 l1,0 l0,1 z m1,1 l1,1", [(3, True), (2, False)]),
])
def test_subpaths(d, sizes):
    got = polylines(d)
    assert [(len(z), c) for z, c in got] == sizes
    if d.startswith("M1,1"):
        assert got[0][0][0] == complex(2, 2) and np.allclose(got[1][0], [3 + 3j, 4 + 4j])


@pytest.mark.parametrize("d, says", [
    ("M0,0 L1_0,2", "unexpected '_'"),  # svgpathtools would skip the _ and read 1, 0, 2
    ("M0,0 Lx", "unexpected 'x'"),
    ("M0,0 L1", "expects 2 values"),
    ("10,10 L1,1", "does not begin with a moveto"),
    ("ZVM", "does not begin with a moveto"),  # svgpathtools: AttributeError on a None position
    ("M0,0 VM", "could not convert"),  # svgpathtools takes the M for V's number
])
def test_errors_are_one_line_input_errors(d, says):
    from svgretarget.errors import InputError

    with pytest.raises(InputError) as info:
        polylines(d)
    assert says in str(info.value) and "\n" not in str(info.value)


@pytest.mark.parametrize("arc", ["A5,5 0 1 0 10,0", "a5,5 0 1 0 0,0", "A5,5 0 0 1 10,10 A5,5 0 1 0 10,10"])
def test_an_arc_whose_ends_coincide_is_omitted(arc):
    # SVG 1.1 F.6.2: the same drawing as without it (svgpathtools' Arc refuses one)
    import svgpathtools

    plain = "M0,0 L10,0 L10,10 Z"
    got = polylines(plain.replace("L10,0", "L10,0 " + arc))
    want = polylines(plain.replace("L10,0", "L10,0 " + arc.rpartition(" A")[0] if arc.count("A") > 1 else "L10,0"))
    assert len(got) == len(want) == 1 and got[0][1] and want[0][1]
    assert np.array_equal(np.unique(got[0][0]), np.unique(want[0][0]))
    assert svgpathtools.path.Arc is svgpathtools.Arc  # put back


def test_a_zero_radius_arc_is_a_line_and_warns_nothing():
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        (z, closed), = polylines("M0,0 A0,5 0 0 1 10,0")
    assert not closed and np.allclose(z, [0, 10])


def test_svgpathtools_is_imported_without_holding_scipy_integrate_back_afterwards():
    # the reader keeps svgpathtools from importing scipy.integrate (0.32 s a process, for arc
    # lengths it never asks for); anything imported later still gets scipy.integrate whole
    import subprocess
    import sys

    code = ("import sys, svgretarget.io.pathdata as p; assert 'scipy.integrate' not in sys.modules; "
            "import scipy.integrate; assert abs(scipy.integrate.quad(lambda x: x, 0, 2)[0] - 2) < 1e-12; "
            "print(len(p.polylines('M0,0 C1,1 2,1 3,0 A1,1 0 0 1 5,0 Z')))")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr


def test_an_all_cubic_subpath_is_read_as_the_mixed_one_reads_its_cubics():
    # the all-cubic subpath goes straight into one array; a line among them takes the general loop
    from svgretarget.io.pathdata import _controls, _read

    segs = _read("M0,0 C1,2 3,4 5,6 C7,8 9,-1 -2,-3.5 L0,0")
    cubic, lines, arcs, own = _controls(segs[:2])
    mixed, mixed_lines, _, _ = _controls(segs)
    assert cubic.shape == (2, 4) and (lines, arcs, own) == ([], [], {}) and mixed_lines == [2]
    assert cubic.tobytes() == mixed[:2].tobytes()
    assert mixed[2].tolist() == [-2 - 3.5j, -2 - 3.5j, 0j, 0j]


def test_samples_of_a_cubic_are_its_bernstein_form_at_j_over_count():
    from svgretarget.io.pathdata import _basis, _read, _sample

    t = np.arange(13) / 13
    u = 1 - t
    assert _basis(13).tobytes() == np.array([u, 3 * t, u * u, 3 * u, t, t * t], dtype=complex).tobytes()
    (seg,) = _read("M0,0 C1,2 3,-4 5,6")
    z = _sample([seg], 13)
    p0, p1, p2, p3 = seg.bpoints()
    assert z.tobytes() == (u * u * (u * p0 + 3 * t * p1) + t * t * (3 * u * p2 + t * p3)).tobytes()


@pytest.mark.parametrize("d", ["M0,0 C1,1 2,1 3,0 Q4,-2 5,0 A2,1 30 0 1 9,0 L9,-3 Z",
                               "M0,0 h10 v10 h-10 z m20,0 q5,5 10,0 t10,0 z",
                               "M0,0 C0,0 10,0 10,0 C10,10 10,10 0,10 Z"])
def test_nodes_of_mixed_segments_and_handles_on_their_nodes(d):
    # corners turn 90 degrees; a cubic whose handles sit on its nodes runs on to the next point
    for z, closed, nodes in polylines(d, nodes=True):
        assert closed and nodes.index[0] == 0 and np.all(np.diff(nodes.index) > 0)
        assert np.all((nodes.turn >= 0) & (nodes.turn <= 180))
    if d.startswith("M0,0 C0,0"):
        assert np.allclose(nodes.turn, [90, 90, 90])


@pytest.mark.parametrize("d, found", [("M0,0 L1,1 Z", False), ("M0,0 L1,1 Z M2,2 L3,3 z", False),
                                      ("M0,0 L1,1 Z L2,2", True), ("M0,0 L1,1 z \n 2,2", True),
                                      ("M0,0 L1,1 Z  m2,2 Z 3,3", True), ("M0,0 L1,1", False)])
def test_a_command_after_a_closepath_is_found_where_the_regex_finds_it(d, found):
    from svgretarget.io.pathdata import _AFTER_Z, _after_z

    assert _after_z(d) is found is bool(_AFTER_Z.search(d))


@pytest.mark.parametrize("d, says", [("M0,0 L1,1\u2003L2,0 Z", None), ("M0,0 L1,1 \u00e9", "unexpected '\u00e9'"),
                                     ("M0,0 L1,1\x1fL2,0 Z", None), ("M0,0 L1,1 L2;0", "unexpected ';'")])
def test_characters_are_checked_as_the_regex_checks_them(d, says):
    # ASCII path data is checked with bytes.translate, anything else with the regex; both agree
    from svgretarget.errors import InputError

    if says is None:
        assert polylines(d)
        return
    with pytest.raises(InputError, match=says):
        polylines(d)


@pytest.mark.parametrize("d", ["M0,0 LNaN,1", "M0,0 L1,inf", "M0,0 L-Infinity,0", "M0,0 Lnan,0"])
def test_nan_and_infinity_in_path_data_are_named(d):
    from svgretarget.errors import InputError
    from svgretarget.io.geometry import path_to_polylines

    with pytest.raises(InputError, match="NaN or infinite numbers"):
        path_to_polylines(d)


def test_samples_that_overflow_are_refused():
    from svgretarget.errors import InputError
    from svgretarget.io.geometry import path_to_polylines

    with pytest.raises(InputError, match="path data gives NaN or infinite coordinates"):
        path_to_polylines("M0,0 C7e307,0 7e307,0 0,1")  # 3 t c1 overflows; the lengths do not
