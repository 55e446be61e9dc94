"""Files saved with a transform on every layer, group and path give the output of the same
geometry written flat."""

import numpy as np
import pytest
from typer.testing import CliRunner

from svgretarget.cli import app
from svgretarget.io.geometry import apply, parse_transform
from svgretarget.io.svgread import read_drawing
from svgretarget.testing import bezier_path_data, scenario_error

T1, T2, T3 = "translate(30,-20) rotate(25)", "scale(1.5,0.8)", "skewX(10) translate(5,5)"


def _file(layers, wrapped):
    """layers: [(label, [(part, outline, style)])]."""
    inv = np.linalg.inv(parse_transform(T1) @ parse_transform(T2) @ parse_transform(T3))
    out = ['<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" '
           'width="400" height="300" viewBox="0 0 400 300">']
    for label, parts in layers:
        if wrapped:
            out.append(f'<g inkscape:groupmode="layer" inkscape:label="{label}" transform="{T1}"><g transform="{T2}">')
        else:
            out.append(f'<g inkscape:groupmode="layer" inkscape:label="{label}">')
        for name, z, style in parts:
            if wrapped:
                out.append(f'<path inkscape:label="{name}" style="{style}" transform="{T3}" '
                           f'd="{bezier_path_data(apply(inv, z), 48, 6)}"/>')
            else:
                out.append(f'<path inkscape:label="{name}" style="{style}" d="{bezier_path_data(z, 48, 6)}"/>')
        out.append("</g></g>" if wrapped else "</g>")
    return "\n".join(out + ["</svg>\n"])


@pytest.fixture
def jobs(tmp_path, hop_module):
    h = hop_module
    keys = ["rest", "squash", "stretch"]
    src = [(k, [("body", z, "fill:#48c")]) for k, z in zip(keys, h.SRC)]
    tgt = [(k, [("body", b, "fill:#eee"), ("eye", e, "fill:#222")]) for k, b, e in zip(keys, h.TGT_BODY, h.TGT_EYE)]
    frames = [(f"f{i}", [("body", z, "fill:#48c")]) for i, z in enumerate(h.frames())]
    paths = {}
    for kind in ("flat", "wrapped"):
        d = tmp_path / kind
        d.mkdir()
        w = kind == "wrapped"
        (d / "sk.svg").write_text(_file(src, w))
        (d / "tk.svg").write_text(_file(tgt, w))
        (d / "fr.svg").write_text(_file(frames, w))
        (d / "job.yaml").write_text("source: {keys: sk.svg, frames: fr.svg}\ntarget: {keys: tk.svg}\n"
                                    "output: {frames: out}\n")
        paths[kind] = d
    return paths


def test_wrapped_equals_flat(jobs):
    for d in jobs.values():
        res = CliRunner().invoke(app, ["run", "-q", str(d / "job.yaml")])
        assert res.exit_code == 0, res.output

    def outlines(d):
        out = []
        for i in range(24):
            drawing, _ = read_drawing(str(d / "out" / f"frame-{i + 1:04d}.svg"))
            out.append([c for p in drawing.parts for c in p.contours])
        return out

    err = scenario_error(outlines(jobs["wrapped"]), outlines(jobs["flat"]))
    assert err.max() < 0.25, err
