"""What real files from other tools need (issue 12), each as a small construction.

Every case is checked against geometry or style computed by hand.
"""

import gzip
import os

import numpy as np
import pytest

from svgretarget.errors import InputError
from svgretarget.io import leftout, xmlsafe
from svgretarget.io.svgread import FrameSource, frame_files, read_drawing, read_layers

SVG = ('<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" '
       'xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" {attrs}>{body}</svg>')


def _file(tmp_path, body, attrs='width="200" height="100" viewBox="0 0 200 100"', name="f.svg"):
    f = tmp_path / name
    f.write_text(SVG.format(attrs=attrs, body=body))
    return str(f)


def _parts(tmp_path, body, **kw):
    return read_drawing(_file(tmp_path, body, **kw))[0].parts


def _bbox(part):
    z = np.concatenate(part.contours)
    return tuple(np.round((z.real.min(), z.imag.min(), z.real.max(), z.imag.max()), 6))


# -- faults --------------------------------------------------------------------------------------

def test_flowroot_regions_are_not_drawn(tmp_path):
    d = read_drawing(_file(tmp_path, '<rect id="r" width="5" height="5"/>'
                                     '<flowRoot id="flow1"><flowRegion><rect width="50" height="50"/></flowRegion>'
                                     '<flowPara>words</flowPara></flowRoot>'))[0]
    assert [p.label for p in d.parts] == ["r"]
    assert d.left_out == (("text", "#flow1"),)


def test_root_svg_styles_are_inherited(tmp_path):
    (p,) = _parts(tmp_path, '<path d="M0,0 L10,10"/>', attrs='fill="none" stroke="#000" opacity="0.5"')
    assert dict(p.style) == {"fill": "none", "stroke": "#000", "opacity": "0.5"}


def test_units_and_percentages(tmp_path):
    r, c, e = _parts(tmp_path, '<rect x="10%" y="50%" width="1in" height="36pt"/>'
                               '<circle cx="1cm" cy="0" r="0.5mm"/>'
                               '<ellipse cx="0" cy="0" rx="10%" ry="10%"/>')
    assert _bbox(r) == (20, 50, 116, 98)  # 10% of 200, 50% of 100, 96 px, 48 px
    mm = 96 / 25.4
    assert np.allclose(_bbox(c), (10 * mm - 0.5 * mm, -0.5 * mm, 10 * mm + 0.5 * mm, 0.5 * mm), atol=1e-6)
    assert np.allclose(_bbox(e), (-20, -10, 20, 10), atol=1e-6)
    (s,) = _parts(tmp_path, '<circle r="10%" stroke="red" stroke-width="1%"/>')
    diag = np.sqrt((200**2 + 100**2) / 2)
    assert np.isclose(_bbox(s)[2], diag / 10) and np.isclose(float(dict(s.style)["stroke-width"]), diag / 100)


def test_stroke_width_is_scaled_by_the_transforms(tmp_path):
    a, b, c, d = _parts(tmp_path, '<g transform="scale(0.1)" stroke="#000"><path d="M0,0 L10,0" stroke-width="2"/>'
                                  '<path d="M0,0 L10,0"/><path d="M0,0 L10,0" style="stroke-width:1mm"/></g>'
                                  '<path d="M0,0 L1,0" stroke="#000" stroke-width="2" transform="rotate(30)"/>')
    assert dict(a.style)["stroke-width"] == "0.2"
    assert dict(b.style)["stroke-width"] == "0.1"  # the initial 1 under the scale
    assert np.isclose(float(dict(c.style)["stroke-width"]), 0.1 * 96 / 25.4, rtol=1e-5)
    assert dict(d.style)["stroke-width"] == "2"  # a rotation leaves widths as written


def test_a_use_of_a_missing_element_is_skipped_and_named(tmp_path):
    path = _file(tmp_path, '<g id="a"><use id="u1" xlink:href="#gone"/><rect id="r" width="1" height="1"/></g>'
                           '<g id="b"><use href="#nowhere"/><rect width="2" height="2"/></g>')
    d = read_drawing(path)[0]
    assert [p.label for p in d.parts] == ["r", "part-2"]
    assert d.left_out == (("use", "#u1 to #gone"), ("use", "to #nowhere"))
    doc = read_layers(path)
    assert [len(x.parts) for x in doc.layers] == [1, 1]
    assert leftout.describe(doc.left_out) == "2 <use>s of missing elements (#u1 to #gone, to #nowhere)"
    assert [len(x.parts) for x in FrameSource(path)] == [1, 1]


def test_svgz_files_are_read_and_frame_folders_take_them(tmp_path):
    text = SVG.format(attrs='viewBox="0 0 10 10"', body='<g id="one"><rect width="3" height="4"/></g>'
                                                         '<g id="two"><rect width="5" height="6"/></g>')
    f = tmp_path / "k.svgz"
    f.write_bytes(gzip.compress(text.encode()))
    assert [_bbox(d.parts[0]) for d in read_layers(str(f)).layers] == [(0, 0, 3, 4), (0, 0, 5, 6)]
    assert [_bbox(d.parts[0]) for d in FrameSource(str(f))] == [(0, 0, 3, 4), (0, 0, 5, 6)]
    assert _bbox(read_drawing(str(f))[0].parts[0]) == (0, 0, 3, 4)
    folder = tmp_path / "frames"
    folder.mkdir()
    (folder / "a.svg").write_text(text)
    (folder / "b.svgz").write_bytes(f.read_bytes())
    (folder / "c.txt").write_text("not a frame")
    assert [os.path.basename(x) for x in frame_files(str(folder))] == ["a.svg", "b.svgz"]
    assert len(FrameSource(str(folder))) == 2


def test_svgz_decompression_is_capped_and_errors_are_one_line(tmp_path, monkeypatch):
    f = tmp_path / "bomb.svgz"
    f.write_bytes(gzip.compress(b"<svg xmlns='http://www.w3.org/2000/svg'><g>" + b" " * 100_000 + b"</g></svg>"))
    monkeypatch.setattr(xmlsafe, "MAX_BYTES", 10_000)
    for read in (read_layers, read_drawing, FrameSource):
        with pytest.raises(InputError, match=r"bomb.svgz: refused: decompresses to more than"):
            list(read(str(f)).layers if read is read_layers else read(str(f)))
    cut = tmp_path / "cut.svgz"
    cut.write_bytes(f.read_bytes()[:40])
    with pytest.raises(InputError, match=r"cut.svgz: not a readable gzip-compressed SVG"):
        read_layers(str(cut))
    with pytest.raises(InputError, match=r"cut.svgz: not a readable gzip-compressed SVG"):
        FrameSource(str(cut))
    lol = tmp_path / "lol.svgz"
    lol.write_bytes(gzip.compress(b'<?xml version="1.0"?><!DOCTYPE s [<!ENTITY a "aaaa">]>'
                                  b"<svg xmlns='http://www.w3.org/2000/svg'><g><path d='&a;'/></g></svg>"))
    with pytest.raises(InputError, match="refused unsafe XML"):
        read_layers(str(lol))


def test_a_root_transform_moves_frames_from_a_folder_as_from_a_layered_file(tmp_path):
    """Issue 11: the same rect read from a folder of frames and from a layered file."""
    attrs = 'width="200" height="100" transform="translate(100,0)"'
    layered = _file(tmp_path, '<g inkscape:groupmode="layer" inkscape:label="f1"><rect width="5" height="5"/></g>',
                    attrs=attrs)
    folder = tmp_path / "frames"
    folder.mkdir()
    _file(folder, '<rect width="5" height="5"/>', attrs=attrs, name="f1.svg")
    from_file = [_bbox(d.parts[0]) for d in FrameSource(layered)]
    from_folder = [_bbox(d.parts[0]) for d in FrameSource(str(folder))]
    assert from_file == from_folder == [(100, 0, 105, 5)]


# -- features ------------------------------------------------------------------------------------

def test_css_style_rules_cascade(tmp_path):
    css = ('<style>rect { fill: red } .a { fill: blue; stroke: green } #r3 { fill: yellow }'
           ' g.outer rect { stroke: black } .imp { fill: purple !important } .a.b { fill: orange }'
           ' .later { fill: gray } .later { fill: white } .hide { display: none }'
           ' @media print { rect { fill: pink } } p:hover { fill: x } rect::before { fill: x }</style>')
    parts = _parts(tmp_path, css + '<g class="outer"><rect id="r1" width="1" height="1"/>'
                                   '<rect id="r2" class="a" width="1" height="1"/>'
                                   '<rect id="r3" class="a" width="1" height="1"/>'
                                   '<rect id="r4" class="a" width="1" height="1" style="fill:lime"/>'
                                   '<rect id="r5" class="imp" width="1" height="1" style="fill:lime"/>'
                                   '<rect id="r6" class="a b" width="1" height="1" fill="navy"/>'
                                   '<rect id="r7" class="later" width="1" height="1"/>'
                                   '<rect id="r8" class="hide" width="1" height="1"/></g>'
                                   '<rect id="r9" class="a" width="1" height="1"/>')
    got = {p.label: dict(p.style) for p in parts}
    assert "r8" not in got  # display:none from a class hides
    assert got["r1"] == {"fill": "red", "stroke": "black"}  # type; descendant
    assert got["r2"]["fill"] == "blue" and got["r2"]["stroke"] == "black"  # .outer rect is more specific
    assert got["r3"]["fill"] == "yellow"  # id over class
    assert got["r4"]["fill"] == "lime"  # the style attribute over rules
    assert got["r5"]["fill"] == "purple"  # !important over the style attribute
    assert got["r6"]["fill"] == "orange"  # two classes over one; rules over presentation attributes
    assert got["r7"]["fill"] == "white"  # the later of equal rules
    assert got["r9"] == {"fill": "blue", "stroke": "green"}


def test_css_rules_in_streamed_layers(tmp_path):
    path = _file(tmp_path, '<defs><style>.k { fill: #123456 } g .k { stroke: red }</style></defs>'
                           + "".join(f'<g inkscape:groupmode="layer" inkscape:label="f{i}">'
                                     f'<rect class="k" width="{i + 1}" height="1"/></g>' for i in range(3)))
    streamed = list(FrameSource(path))
    assert [dict(d.parts[0].style) for d in streamed] == [{"fill": "#123456", "stroke": "red"}] * 3
    assert [dict(d.parts[0].style) for d in read_layers(path).layers] == [{"fill": "#123456", "stroke": "red"}] * 3


def test_nested_svg_viewports(tmp_path):
    a, b, c = _parts(tmp_path,
                     '<svg x="10" y="20" width="40" height="20" viewBox="0 0 10 10"><rect width="10" height="10"/></svg>'
                     '<svg x="10" y="20" width="40" height="20" viewBox="0 0 10 10" preserveAspectRatio="none">'
                     '<rect width="10" height="10"/></svg>'
                     '<svg width="50%" height="50%" viewBox="0 0 10 10" preserveAspectRatio="xMinYMax slice">'
                     '<rect y="5" width="10" height="50%"/></svg>')
    assert _bbox(a) == (20, 20, 40, 40)  # meet: scale 2, centred in x
    assert _bbox(b) == (10, 20, 50, 40)  # none: 4 by 2
    assert _bbox(c) == (0, 0, 100, 50)  # slice: scale 10 into 100 x 50, bottom aligned; 50% of the viewBox


def test_symbols_fill_the_use_width_and_height(tmp_path):
    a, b = _parts(tmp_path, '<defs><symbol id="s" viewBox="0 0 10 10" fill="red"><rect width="10" height="10"/></symbol>'
                            '<symbol id="t"><rect width="50%" height="1"/></symbol></defs>'
                            '<use xlink:href="#s" x="5" y="5" width="20" height="40"/>'
                            '<use xlink:href="#t" width="30" height="10"/>')
    assert _bbox(a) == (5, 15, 25, 35) and dict(a.style)["fill"] == "red"
    assert _bbox(b) == (0, 0, 15, 1)


def test_switch_draws_its_first_child_whose_conditions_pass(tmp_path):
    parts = _parts(tmp_path, '<switch><foreignObject requiredExtensions="http://ns.adobe.com/AI"/>'
                             '<g requiredExtensions="http://example.com/x"><rect id="no1" width="1" height="1"/></g>'
                             '<desc>not drawn</desc>'
                             '<rect id="de" systemLanguage="de" width="1" height="1"/>'
                             '<rect id="en" systemLanguage="fr, en-GB" width="1" height="1"/>'
                             '<rect id="no2" width="1" height="1"/></switch>'
                             '<rect id="alone" systemLanguage="de" width="1" height="1"/>'
                             '<switch><rect id="first" requiredFeatures="http://www.w3.org/TR/SVG11/feature#Shape" '
                             'width="1" height="1"/><rect id="no3" width="1" height="1"/></switch>')
    assert [p.label for p in parts] == ["en", "first"]


def test_visibility_visible_inside_a_hidden_group(tmp_path):
    parts = _parts(tmp_path, '<g visibility="hidden"><rect id="no" width="1" height="1"/>'
                             '<rect id="yes" visibility="visible" width="1" height="1"/>'
                             '<g style="visibility:visible"><rect id="also" width="1" height="1"/></g></g>'
                             '<g display="none"><rect id="never" visibility="visible" width="1" height="1"/></g>')
    assert [p.label for p in parts] == ["yes", "also"]


def test_what_is_left_out_is_recorded_with_ids(tmp_path):
    body = ('<defs><clipPath id="clip1"><rect width="1" height="1"/></clipPath><mask id="m"/><filter id="blur"/>'
            '<marker id="arrow"/></defs>'
            '<g id="a" clip-path="url(#clip1)"><rect width="5" height="5" clip-path="url(#clip7)"/>'
            '<rect width="5" height="5" style="clip-path:url(&quot;#clip1&quot;)"/>'
            '<path d="M0,0 L5,5" style="marker-end:url(#arrow)" filter="url(#blur)" mask="url(#m)"/>'
            '<text id="title">Hi</text><text>again</text><image width="3" height="3"/>'
            '<text id="unseen" display="none">x</text></g>')
    d = read_drawing(_file(tmp_path, body))[0]
    assert len(d.parts) == 3
    assert leftout.describe(d.left_out) == ("2 clip-paths (#clip1, #clip7), 1 mask (#m), 1 filter (#blur), "
                                            "1 marker (#arrow), 2 texts (#title), 1 image")
    assert leftout.line(()) == ""


def test_left_out_of_several_drawings():
    a = (("text", "#t"), ("text", ""), ("clip-path", "#c"))
    b = (("text", ""), ("text", ""), ("clip-path", "#c"), ("image", "#i"))
    assert leftout.merge(a, b) == (("text", "#t"), ("text", ""), ("text", ""), ("clip-path", "#c"), ("image", "#i"))
    assert leftout.describe([("text", f"#t{i}") for i in range(7)]) == "7 texts (#t0, #t1, #t2, #t3, #t4, ...)"


def test_streamed_layers_with_sibling_selectors_read_the_whole_document(tmp_path):
    path = _file(tmp_path, '<style>g:last-child rect { fill: red } g + g rect { stroke: blue }</style>'
                           + "".join(f'<g inkscape:groupmode="layer" inkscape:label="f{i}">'
                                     f'<rect width="{i + 1}" height="1"/></g>' for i in range(3)))
    want = [{}, {"stroke": "blue"}, {"fill": "red", "stroke": "blue"}]
    assert [dict(d.parts[0].style) for d in read_layers(path).layers] == want
    assert [dict(d.parts[0].style) for d in FrameSource(path)] == want


def test_frame_source_says_what_its_frames_left_out(tmp_path):
    path = _file(tmp_path, '<g inkscape:groupmode="layer" inkscape:label="a"><rect width="1" height="1"/><text>x</text>'
                           '<text>y</text></g><g inkscape:groupmode="layer" inkscape:label="b">'
                           '<rect width="1" height="1" clip-path="url(#c)"/><text>z</text></g>')
    src = FrameSource(path)
    assert src.left_out == ()  # nothing read yet
    list(src)
    assert leftout.describe(src.left_out) == "2 texts, 1 clip-path (#c)"
    assert read_layers(path).left_out == src.left_out


def test_a_bad_root_transform_is_a_one_line_error(tmp_path):
    path = _file(tmp_path, '<g id="a"><rect width="1" height="1"/></g>', attrs='transform="wobble(1)"')
    for read in (read_layers, read_drawing, lambda p: list(FrameSource(p))):
        with pytest.raises(InputError, match=r"f.svg: root <svg>: cannot read transform 'wobble\(1\)'"):
            read(path)
