"""Reader cases, each checked against geometry computed by hand."""

import os

import numpy as np
import pytest

from svgretarget.core.contour import signed_area
from svgretarget.errors import InputError
from svgretarget.io.geometry import parse_transform, path_to_polylines
from svgretarget.io.svgread import frame_files, read_drawing, read_layers

FIX = os.path.join(os.path.dirname(__file__), "fixtures")


def _bbox(z):
    return (z.real.min(), z.imag.min(), z.real.max(), z.imag.max())


def test_nested_transforms_and_hidden_layers():
    doc = read_layers(os.path.join(FIX, "transforms.svg"))
    assert [d.label for d in doc.layers] == ["A", "B"]
    assert doc.page.viewbox == "0 0 200 200" and doc.page.width == "100"
    # rect 10x5 rotated 90 deg: x in [-5, 0], y in [0, 10]; scale 2; translate (10, 20)
    z = doc.layers[0].parts[0].contours[0]
    assert np.allclose(_bbox(z), (0, 20, 10, 40))
    # a hidden layer is still a pose; hidden elements inside it are not drawn
    b = doc.layers[1]
    assert [p.label for p in b.parts] == ["p"]
    assert np.allclose(_bbox(b.parts[0].contours[0]), (5, 5, 15, 15))


def test_use_shapes_styles_holes_and_open_paths():
    d, page = read_drawing(os.path.join(FIX, "use_shapes.svg"))
    parts = d.parts
    assert len(parts) == 5
    dot, ell, tri, holed, line = parts
    assert np.allclose(_bbox(dot.contours[0]), (8, 18, 12, 22), atol=1e-6)
    assert dict(dot.style)["fill"] == "red" and dict(dot.style)["opacity"] == "0.5"
    assert dict(ell.style)["fill"] == "green" and dict(ell.style)["stroke"] == "blue"
    assert np.isclose(abs(signed_area(ell.contours[0])), np.pi * 8, rtol=1e-3)
    assert np.isclose(abs(signed_area(tri.contours[0])), 6.0)
    assert len(holed.contours) == 2 and all(holed.closed)
    # semicircle bulging to y < 0 (sweep 1 from (0,0) to (10,0) in y-down space) on a 10x10 box
    assert np.isclose(_bbox(holed.contours[0])[1], -5, atol=1e-3)
    assert line.closed == (False,)


def test_arc_and_relative_commands():
    (z, closed), = path_to_polylines("m 10,10 a 5,5 0 1 0 10,0 a 5,5 0 1 0 -10,0 z")
    assert closed
    assert np.allclose(np.abs(z - (15 + 10j)), 5, atol=1e-9)


def test_transform_parser():
    m = parse_transform("translate(3) rotate(90, 1, 1) skewX(0) scale(2 3)")
    p = m @ np.array([1, 0, 1.0])
    # scale -> (2, 0); rotate 90 about (1,1) -> (2, 2); translate 3 -> (5, 2)
    assert np.allclose(p[:2], (5, 2))
    with pytest.raises(ValueError):
        parse_transform("rotate(nan)")
    with pytest.raises(ValueError):
        parse_transform("wobble(3)")


def test_layers_fall_back_to_groups_and_frames_from_folder(tmp_path):
    svg = ('<svg xmlns="http://www.w3.org/2000/svg"><g id="one"><path d="M0,0 L1,0 L1,1 Z"/></g>'
           '<g id="two"><path d="M0,0 L2,0 L2,2 Z"/></g></svg>')
    f = tmp_path / "k.svg"
    f.write_text(svg)
    assert [d.label for d in read_layers(str(f)).layers] == ["one", "two"]
    (tmp_path / "frames").mkdir()
    for name in ("b.svg", "a.svg"):
        (tmp_path / "frames" / name).write_text(svg)
    files = frame_files(str(tmp_path / "frames"))
    assert [os.path.basename(x) for x in files] == ["a.svg", "b.svg"]
    assert frame_files(str(tmp_path / "frames" / "*.svg")) == files
    assert frame_files(str(f)) is None


@pytest.mark.parametrize("content, message", [
    ("", "empty"),
    ("<html><body/></html>", "not an SVG"),
    ("<svg xmlns='http://www.w3.org/2000/svg'><g>", "malformed XML"),
    ("<svg xmlns='http://www.w3.org/2000/svg'><g id='x'><rect width='0' height='1'/></g></svg>",
     "layer 'x' has no drawable paths"),
    ('<?xml version="1.0"?><!DOCTYPE s [<!ENTITY a "aaaa"><!ENTITY b "&a;&a;">]>'
     "<svg xmlns='http://www.w3.org/2000/svg'><g><path d='&b;'/></g></svg>", "entities"),
])
def test_bad_files_name_the_problem(tmp_path, content, message):
    f = tmp_path / "bad.svg"
    f.write_text(content)
    with pytest.raises(InputError, match=message) as info:
        read_layers(str(f))
    assert str(f) in str(info.value)


def test_missing_file():
    with pytest.raises(InputError, match="no such file"):
        read_layers("/nonexistent/x.svg")


def test_match_labels():
    from svgretarget.io.svgread import match_labels

    assert match_labels(["a", "b", "c"], ["c", "a", "b"]) == [1, 2, 0]
    assert match_labels(["a", "b"], ["a", "x"]) == [0, 1]  # not alike: document order
    assert match_labels(["a", "a"], ["a", "a"]) == [0, 1]  # not unique: document order


def _layered(tmp_path, body, name="f.svg"):
    f = tmp_path / name
    f.write_text('<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" '
                 'xmlns:xlink="http://www.w3.org/1999/xlink" width="10" height="20" viewBox="0 0 10 20">'
                 + body + "</svg>")
    return str(f)


def _same(a, b):
    assert [d.label for d in a] == [d.label for d in b]
    for x, y in zip(a, b):
        assert len(x.parts) == len(y.parts)
        for p, q in zip(x.parts, y.parts):
            assert p.label == q.label and p.style == q.style and p.closed == q.closed
            assert all(np.array_equal(u, v) for u, v in zip(p.contours, q.contours))


def test_frame_source_streams_the_same_layers(tmp_path):
    from svgretarget.io.svgread import FrameSource

    body = ('<defs><circle id="dot" r="2"/></defs>'
            + "".join(f'<g inkscape:groupmode="layer" inkscape:label="f{i}" transform="translate({i},0)">'
                      f'<path d="M0,0 L{i + 1},0 L0,3 Z"/><use xlink:href="#dot" x="{i}"/></g>' for i in range(5)))
    path = _layered(tmp_path, body)
    src = FrameSource(path)
    assert len(src) == 5 and src.page.viewbox == "0 0 10 20"
    _same(list(src), read_layers(path).layers)
    _same([src[3]], [read_layers(path).layers[3]])
    _same(list(src), list(src))  # iterable again


def test_a_sampled_frame_travels_as_its_path_data(tmp_path):
    # a worker sends its batch's frames back: pickled, a deferred part carries its path data,
    # not the samples taken from it, and samples the same outline again where it lands
    import pickle

    from svgretarget.io.svgread import FrameSource

    body = "".join(f'<g inkscape:groupmode="layer" inkscape:label="f{i}"><path d="M0,0 C{i},9 9,9 9,0 Z"/>'
                   f'<path d="M20,0 L30,{i + 1} L20,9 Z"/></g>' for i in range(3))
    frames = list(FrameSource(_layered(tmp_path, body)))
    light = len(pickle.dumps(frames))
    _same(frames, read_layers(_layered(tmp_path, body, "again.svg")).layers)  # samples every part
    again = pickle.loads(pickle.dumps(frames))
    assert len(pickle.dumps(frames)) == light
    assert all(p._outlines.value is None for d in again for p in d.parts)
    _same(again, frames)


def test_frame_source_falls_back_for_uses_across_layers(tmp_path):
    from svgretarget.io.svgread import FrameSource

    body = ('<g inkscape:groupmode="layer" inkscape:label="a"><path id="shape" d="M0,0 L4,0 L0,4 Z"/></g>'
            '<g inkscape:groupmode="layer" inkscape:label="b"><use xlink:href="#shape" x="2"/></g>')
    path = _layered(tmp_path, body)
    _same(list(FrameSource(path)), read_layers(path).layers)


def test_frame_source_groups_folders_and_errors(tmp_path):
    from svgretarget.io.svgread import FrameSource

    groups = _layered(tmp_path, '<g id="one"><path d="M0,0 L1,0 L1,1 Z"/></g><g id="two"><path d="M0,0 L2,0 L2,2 Z"/></g>')
    assert [d.label for d in FrameSource(groups)] == ["one", "two"]
    folder = tmp_path / "frames"
    folder.mkdir()
    for name in ("b.svg", "a.svg"):
        (folder / name).write_text(open(groups).read())
    (folder / "c.svg").write_text("<svg xmlns='http://www.w3.org/2000/svg'><g>")
    src = FrameSource(str(folder), tolerant=True)
    got = list(src)
    assert [d.label for d in got] == ["a", "b", "c"] and got[2].error and "malformed XML" in got[2].error
    with pytest.raises(InputError, match="c.svg"):
        list(FrameSource(str(folder)))
    bad = _layered(tmp_path, '<g inkscape:groupmode="layer" inkscape:label="x"><text>no paths</text></g>', "e.svg")
    assert FrameSource(bad, tolerant=True)[0].error.endswith("layer 'x' has no drawable paths (left out: 1 text)")
    with pytest.raises(InputError, match="no layers or top-level groups"):
        FrameSource(_layered(tmp_path, "<rect width='1' height='1'/>", "n.svg"))
    broken = tmp_path / "broken.svg"
    broken.write_text("<svg xmlns='http://www.w3.org/2000/svg'>\n<g>\n</svg>")
    with pytest.raises(InputError, match=r"broken.svg:3:\d+: malformed XML"):
        FrameSource(str(broken))


EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "..", "examples")


@pytest.mark.parametrize("name", ["hop", "jumper", "walker", "frog_rabbit"])
def test_streamed_frames_sample_their_path_data_when_used(name, monkeypatch):
    # the frame source walks the XML only; each part's path data is sampled on first use (in a
    # worker, with several), giving exactly what reading the whole file at once gives
    import pickle

    from svgretarget.io import svgread
    from svgretarget.io.drawing import DeferredPart
    from svgretarget.io.frames import FrameSource

    path = os.path.join(EXAMPLES, name, "source_frames.svg")
    whole = read_layers(path).layers
    sampled = []
    real = svgread.path_to_polylines
    monkeypatch.setattr(svgread, "path_to_polylines", lambda d, **kw: sampled.append(d) or real(d, **kw))
    frames = list(FrameSource(path))
    assert sampled == [] and all(isinstance(p, DeferredPart) for d in frames for p in d.parts)
    frames = pickle.loads(pickle.dumps(frames))  # as a batch goes to a worker
    for a, b in zip(frames, whole, strict=True):
        assert [p.label for p in a.parts] == [p.label for p in b.parts]
        for pa, pb in zip(a.parts, b.parts):
            assert pa.style == pb.style and pa.closed == pb.closed
            assert all(np.array_equal(x, y) for x, y in zip(pa.contours, pb.contours, strict=True))
    assert sampled


def test_a_bad_path_in_a_streamed_frame_is_named_when_used(tmp_path):
    from svgretarget.io.frames import FrameSource

    svg = tmp_path / "frames.svg"
    svg.write_text('<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/'
                   'inkscape"><g inkscape:groupmode="layer" inkscape:label="f1"><path id="ok" d="M0 0 L10 0 L0 10Z"/>'
                   '</g><g inkscape:groupmode="layer" inkscape:label="f2"><path id="bad" d="M0 0 L10 0 Q"/></g></svg>')
    frames = list(FrameSource(str(svg)))
    assert len(frames[0].parts[0].contours) == 1
    with pytest.raises(InputError, match=r"frames\.svg: layer 'f2', part 'bad': path data"):
        frames[1].parts[0].contours
