"""Raster source frames (images, GIF, video) and the trace stage, against ground truth by
construction: outlines of known geometry drawn with exact anti-aliasing (each pixel's coverage,
16 x 16 samples a pixel), traced, and measured against the true outline."""

import os

import numpy as np
import pytest
from typer.testing import CliRunner

pytest.importorskip("skimage")
pytest.importorskip("PIL")

from PIL import Image  # noqa: E402

from svgretarget.cli import app  # noqa: E402
from svgretarget.config import ConfigError, KeyFrames, parse_job  # noqa: E402
from svgretarget.errors import InputError  # noqa: E402
from svgretarget.io.frames import FrameSource, open_frames  # noqa: E402
from svgretarget.io.raster import RasterSource, is_raster  # noqa: E402
from svgretarget.io.svgread import read_drawing  # noqa: E402
from svgretarget.io.tracing import TraceSettings, trace_pixels  # noqa: E402

runner = CliRunner()
BLUE, WHITE = np.array([74, 144, 217]), np.array([255, 255, 255])


def coverage(poly, width, height, s=16):
    """Each pixel's exact-ish coverage by a polygon in user units (pixel (r, c) spans
    [c, c+1] x [r, r+1]): s x s samples at the sub-pixel centres."""
    from skimage.draw import polygon

    p = np.asarray(poly, float)
    m = np.zeros((height * s, width * s), bool)
    rr, cc = polygon(p[:, 1] * s - 0.5, p[:, 0] * s - 0.5, m.shape)
    m[rr, cc] = True
    return m.reshape(height, s, width, s).mean(axis=(1, 3))


def paint(cov, fg=BLUE, bg=WHITE):
    return np.round(cov[..., None] * fg + (1 - cov[..., None]) * bg).astype(np.uint8)


def star(cx=256, cy=256, r=150, a=40, n=400, lobes=5):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    rr = r + a * np.cos(lobes * t)
    return np.c_[cx + rr * np.cos(t), cy + rr * np.sin(t)]


def to_polygon_distance(z, poly):
    """Mean and max distance of the points z (complex) to the closed polygon's edges."""
    pts = np.c_[z.real, z.imag]
    a, b = poly, np.roll(poly, -1, axis=0)
    ab = b - a
    t = np.clip(((pts[:, None] - a) * ab).sum(-1) / (ab * ab).sum(-1), 0, 1)
    d = np.sqrt((((a + t[..., None] * ab) - pts[:, None]) ** 2).sum(-1)).min(axis=1)
    return d.mean(), d.max()


def test_trace_accuracy_on_a_clean_512_render():
    poly = star()
    parts = trace_pixels(paint(coverage(poly, 512, 512)), TraceSettings(), "star")
    assert len(parts) == 1 and len(parts[0].contours) == 1
    mean, worst = to_polygon_distance(parts[0].contours[0], poly)
    print(f"star 512 px: mean {mean:.4f} px, max {worst:.4f} px")
    assert mean < 0.05 and worst < 0.3


def test_pixel_edges_are_the_origin():
    # a 10 x 10 square from (10, 10): traced on the SVG's coordinates, not half a pixel off
    sq = [(10, 10), (20, 10), (20, 20), (10, 20)]
    z = trace_pixels(paint(coverage(sq, 32, 32)), TraceSettings(), "sq")[0].contours[0]
    assert abs(z.real.min() - 10) < 0.02 and abs(z.real.max() - 20) < 0.02
    assert abs(z.imag.min() - 10) < 0.02 and abs(z.imag.max() - 20) < 0.02
    # off the grid too (the edges, away from the corners)
    sq = [(10.3, 10.6), (20.25, 10.6), (20.25, 20.8), (10.3, 20.8)]
    z = trace_pixels(paint(coverage(sq, 32, 32)), TraceSettings(), "sq")[0].contours[0]
    left, top = z.real[np.abs(z.imag - 15.7) < 3].min(), z.imag[np.abs(z.real - 15.3) < 3].min()
    assert abs(left - 10.3) < 0.06 and abs(top - 10.6) < 0.06, (left, top)


def test_holes_and_largest_region():
    outer, inner = star(r=150, a=20), star(r=60, a=0)[::-1]
    cov = coverage(outer, 512, 512) - coverage(inner, 512, 512)
    speck = coverage([(20, 20), (30, 20), (30, 30), (20, 30)], 512, 512)  # a second, smaller region
    px = paint(np.clip(cov + speck, 0, 1))
    parts = trace_pixels(px, TraceSettings(), "ring")
    assert len(parts[0].contours) == 2  # the outline and its hole; the speck is not the largest
    assert to_polygon_distance(parts[0].contours[0], outer)[0] < 0.08
    assert to_polygon_distance(parts[0].contours[1], inner)[0] < 0.08
    assert len(trace_pixels(px, TraceSettings(holes=False), "ring")[0].contours) == 1
    assert len(trace_pixels(px, TraceSettings(keep="all"), "ring")[0].contours) == 3


def test_alpha_and_parts_by_colour():
    a, b = star(cx=150, cy=256, r=80, a=10), star(cx=380, cy=256, r=80, a=10)
    ca, cb = coverage(a, 512, 512), coverage(b, 512, 512)
    rgba = np.zeros((512, 512, 4), np.uint8)
    rgba[..., :3] = BLUE
    rgba[..., 3] = np.round(ca * 255)
    z = trace_pixels(rgba, TraceSettings(), "alpha")[0].contours[0]  # auto: the border is transparent
    assert to_polygon_distance(z, a)[0] < 0.08
    red = np.array([220, 40, 40])
    px = np.round(WHITE + ca[..., None] * (BLUE - WHITE) + cb[..., None] * (red - WHITE)).astype(np.uint8)
    parts = trace_pixels(px, TraceSettings(parts=("left=#4a90d9", "right=#dc2828")), "two")
    assert [p.label for p in parts] == ["left", "right"]
    assert to_polygon_distance(parts[0].contours[0], a)[0] < 0.1
    assert to_polygon_distance(parts[1].contours[0], b)[0] < 0.1


def moving_square(n=6, size=64):
    frames = []
    for i in range(n):
        x = 8 + 5 * i
        frames.append(paint(coverage([(x, 20), (x + 16, 20), (x + 16, 36), (x, 36)], size, size)))
    return frames


def _centres(source):
    out = []
    for f in source:
        z = trace_pixels(f.pixels, TraceSettings(), f.where)[0].contours[0]
        out.append(float(z.real.mean()))
    return out


def test_gif_decodes_in_order(tmp_path):
    imageio = pytest.importorskip("imageio.v3")
    path = str(tmp_path / "clip.gif")
    imageio.imwrite(path, np.stack(moving_square()), duration=80, loop=0)
    src = open_frames(path)
    assert isinstance(src, RasterSource) and len(src) == 6
    assert src.page.width == "64" and src.page.viewbox == "0 0 64 64"
    xs = _centres(src)
    assert np.allclose(xs, [16 + 5 * i for i in range(6)], atol=0.3), xs
    assert src[3].number == 4 and src[3].where == f"{path}: frame 4"


def test_mp4_decodes_in_order(tmp_path):
    pytest.importorskip("imageio_ffmpeg")
    imageio = pytest.importorskip("imageio.v2")
    path = str(tmp_path / "clip.mp4")
    # 64 px: a multiple of 16, so ffmpeg does not resize
    imageio.mimwrite(path, moving_square(8), fps=12, macro_block_size=16, quality=9)
    src = open_frames(path)
    assert len(src) == 8 and src.page.width == "64"
    xs = _centres(src)
    assert np.allclose(xs, [16 + 5 * i for i in range(8)], atol=0.5), xs
    assert [f.number for f in src.pick([5, 1])] == [6, 2]


def test_folder_and_glob_of_images(tmp_path):
    for i, px in enumerate(moving_square(3)):
        Image.fromarray(px).save(tmp_path / f"f{i + 1:02d}.png")
    assert is_raster(str(tmp_path)) and is_raster(str(tmp_path / "*.png"))
    for spec in (str(tmp_path), str(tmp_path / "f*.png")):
        src = open_frames(spec)
        assert [f.label for f in src] == ["f01", "f02", "f03"]
    assert not is_raster(os.path.join(os.path.dirname(__file__), "..", "examples", "hop", "source_frames.svg"))


# -- jobs -------------------------------------------------------------------------------------

def render_svg_frames(svg: str, out, fg=BLUE):
    """Each frame of an SVG frames input, its closed outlines filled (no stroke), as a PNG of
    the page's size: the traced outline should be the SVG's own."""
    src = FrameSource(svg)
    w, h = int(float(src.page.width)), int(float(src.page.height))
    os.makedirs(out, exist_ok=True)
    pngs = []
    for i, d in enumerate(src):
        cov = np.zeros((h, w))
        for p in d.parts:
            for z in p.contours:
                cov = np.maximum(cov, coverage(np.c_[z.real, z.imag], w, h, 8))
        pngs.append(paint(cov, fg))
        Image.fromarray(pngs[-1]).save(os.path.join(out, f"frame{i + 1:03d}.png"))
    return pngs


@pytest.fixture(scope="module")
def hop_png(tmp_path_factory):
    root = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "examples", "hop")
    out = tmp_path_factory.mktemp("hop_png")
    pngs = render_svg_frames(os.path.join(root, "source_frames.svg"), out / "png")
    return root, out, pngs


def _write_job(path, keys, frames, target, out, extra=""):
    import json

    with open(path, "w") as fh:
        fh.write(f"source: {{keys: {json.dumps(keys) if isinstance(keys, str) else keys}, "
                 f"frames: {json.dumps(frames)}}}\n"
                 f"target: {{keys: {json.dumps(target)}}}\noutput: {{frames: {json.dumps(out)}}}\n{extra}")


def _outlines(folder):
    names = sorted(f for f in os.listdir(folder) if f.endswith(".svg"))
    return [[z for p in read_drawing(os.path.join(folder, f))[0].parts for z in p.contours] for f in names]


def _gap(a, b):
    """Symmetric mean nearest-point distance of two dense outlines."""
    d = np.abs(a[:, None] - b[None, :])
    return 0.5 * (d.min(axis=1).mean() + d.min(axis=0).mean())


def _run_pair(root, out, frames, name):
    tgt = os.path.join(root, "target_keys.svg")
    keys = os.path.join(root, "source_keys.svg")
    _write_job(out / f"{name}.yaml", keys, frames, tgt, str(out / f"out_{name}"))
    res = runner.invoke(app, ["run", str(out / f"{name}.yaml"), "-q"])
    assert res.exit_code == 0, res.output
    if not (out / "vector").exists():
        _write_job(out / "vector.yaml", keys, os.path.join(root, "source_frames.svg"), tgt, str(out / "vector"))
        assert runner.invoke(app, ["run", str(out / "vector.yaml"), "-q"]).exit_code == 0
    ra, ve = _outlines(out / f"out_{name}"), _outlines(out / "vector")
    assert len(ra) == len(ve) == 24
    gaps = [_gap(za, zb) for fa, fb in zip(ra, ve) for za, zb in zip(fa, fb)]
    print(f"{name}: retargeted outline vs the vector job's: mean {np.mean(gaps):.4f}, max {np.max(gaps):.4f}")
    return gaps


def test_raster_job_end_to_end_matches_the_vector_job(hop_png):
    root, out, _ = hop_png
    gaps = _run_pair(root, out, str(out / "png"), "png")
    assert np.mean(gaps) < 0.1 and np.max(gaps) < 0.3
    # the page is the image's size
    head = open(out / "out_png" / "frame-0001.svg").read(400)
    assert 'viewBox="0 0 400 300"' in head and 'width="400"' in head


def test_raster_job_through_a_gif(hop_png):
    imageio = pytest.importorskip("imageio.v3")
    root, out, pngs = hop_png
    imageio.imwrite(out / "hop.gif", np.stack(pngs), duration=80, loop=0)
    gaps = _run_pair(root, out, str(out / "hop.gif"), "gif")
    assert np.mean(gaps) < 0.15


def test_keys_as_frame_numbers(hop_png, tmp_path):
    root, out, _ = hop_png
    data = {"source": {"keys": {"frames": [1, 8, 16]}, "frames": str(out / "png")},
            "target": {"keys": os.path.join(root, "target_keys.svg")}, "output": {"frames": str(tmp_path / "o")}}
    spec = parse_job(data, str(tmp_path))
    assert spec.source.keys == KeyFrames((1, 8, 16))
    assert [s.use for s in spec.pipeline][:3] == ["load", "trace", "sample"]
    from svgretarget.pipeline import run

    job = run(spec)
    assert [d.label for d in job.source_keys.layers] == ["frame001", "frame008", "frame016"]
    # the key frames themselves are reproduced by their own key
    for k, n in enumerate((1, 8, 16)):  # weights: (frames, bands, keys)
        assert np.allclose(job.fit.weights[n - 1], np.eye(3)[k], atol=0.01), job.fit.weights[n - 1]
    # vector keys as frame numbers of vector frames work too
    data["source"]["frames"] = os.path.join(root, "source_frames.svg")
    spec = parse_job(data, str(tmp_path))
    assert "trace" not in [s.use for s in spec.pipeline]
    assert [d.label for d in run(spec).source_keys.layers] == ["frame 01", "frame 08", "frame 16"]
    data["source"]["keys"] = {"frames": [1, 99]}
    with pytest.raises(InputError, match="frame 99 is not in"):
        run(parse_job(data, str(tmp_path)))
    data["source"]["keys"] = {"frame": [1]}
    with pytest.raises(ConfigError, match="source.keys"):
        parse_job(data, str(tmp_path))


def test_raster_keys(hop_png, tmp_path):
    root, out, pngs = hop_png
    keys = tmp_path / "keys"
    keys.mkdir()
    for n in (1, 8, 16):
        Image.fromarray(pngs[n - 1]).save(keys / f"k{n:02d}.png")
    data = {"source": {"keys": str(keys), "frames": os.path.join(root, "source_frames.svg")},
            "target": {"keys": os.path.join(root, "target_keys.svg")}, "output": {"frames": str(tmp_path / "o")}}
    from svgretarget.pipeline import run

    job = run(parse_job(data, str(tmp_path)))  # raster keys, vector frames
    assert [d.label for d in job.source_keys.layers] == ["k01", "k08", "k16"]
    assert job.fit.weights.shape[0] == 24


def test_explicit_pipeline_without_trace_is_refused(hop_png, tmp_path):
    root, out, _ = hop_png
    data = {"source": {"keys": os.path.join(root, "source_keys.svg"), "frames": str(out / "png")},
            "target": {"keys": os.path.join(root, "target_keys.svg")}, "output": {"frames": str(tmp_path / "o")},
            "pipeline": ["load", "sample", "register", "fourier", "multiscale", "retarget", "write"]}
    with pytest.raises(ConfigError, match="needs a tracing stage"):
        parse_job(data, str(tmp_path))
    data["pipeline"].insert(1, {"use": "trace", "with": {"tolerance": 0.2}})
    assert parse_job(data, str(tmp_path)).pipeline[1].config.tolerance == 0.2


# -- bad input --------------------------------------------------------------------------------

def _one_line_error(res, *needles):
    assert res.exit_code == 1, res.output
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), res.output
    for n in needles:
        assert n in lines[0], (n, lines[0])


def _bad_clip(hop_png, tmp_path, bad: dict):
    import shutil

    root, out, _ = hop_png
    frames = tmp_path / "frames"
    shutil.copytree(out / "png", frames)
    for name, content in bad.items():
        if isinstance(content, bytes):
            (frames / name).write_bytes(content)
        else:
            Image.fromarray(content).save(frames / name)
    _write_job(tmp_path / "job.yaml", os.path.join(root, "source_keys.svg"), str(frames),
               os.path.join(root, "target_keys.svg"), str(tmp_path / "o"))
    return frames


def test_frame_with_no_figure_is_named(hop_png, tmp_path):
    frames = _bad_clip(hop_png, tmp_path, {"frame005.png": np.full((300, 400, 3), 255, np.uint8)})
    res = runner.invoke(app, ["run", str(tmp_path / "job.yaml"), "-q"])
    _one_line_error(res, str(frames / "frame005.png"), "no figure")
    res = runner.invoke(app, ["run", str(tmp_path / "job.yaml"), "-q", "--skip-bad-frames"])
    assert res.exit_code == 0, res.output
    assert "frame005" in res.output
    assert len(os.listdir(tmp_path / "o")) - 1 == 23  # the manifest too


def test_undecodable_frame_is_named(hop_png, tmp_path):
    frames = _bad_clip(hop_png, tmp_path, {"frame007.png": b"not a png at all"})
    res = runner.invoke(app, ["run", str(tmp_path / "job.yaml"), "-q"])
    _one_line_error(res, str(frames / "frame007.png"), "cannot decode")
    res = runner.invoke(app, ["run", str(tmp_path / "job.yaml"), "-q", "--skip-bad-frames"])
    assert res.exit_code == 0, res.output


def test_undecodable_clip_and_gif_frame_named(tmp_path):
    pytest.importorskip("imageio_ffmpeg")
    bad = tmp_path / "clip.mp4"
    bad.write_bytes(b"\x00\x00\x00\x18ftypmp42" + b"garbage" * 100)
    with pytest.raises(InputError, match=r"clip.mp4: cannot decode the video") as exc:
        open_frames(str(bad))
    assert "\n" not in str(exc.value)
    imageio = pytest.importorskip("imageio.v3")
    frames = moving_square(4)
    frames[2] = np.full_like(frames[2], 255)
    gif = str(tmp_path / "c.gif")
    imageio.imwrite(gif, np.stack(frames), duration=80, loop=0)
    with pytest.raises(InputError, match=r"c.gif: frame 3: no figure"):
        [trace_pixels(f.pixels, TraceSettings(), f.where) for f in open_frames(gif)]


def test_without_the_raster_extra(tmp_path, monkeypatch):
    import sys

    Image.fromarray(moving_square(1)[0]).save(tmp_path / "a.png")
    monkeypatch.setitem(sys.modules, "PIL.Image", None)
    with pytest.raises(InputError, match=r"pip install 'svgretarget\[raster\]'") as exc:
        open_frames(str(tmp_path))
    assert "\n" not in str(exc.value)


def test_retarget_error_against_the_truth_png_gif_mp4(hop_png, hop_module):
    """The issue's measure: the retarget's error to the true target, raster against the same
    frames given as SVG (within 1.25x through PNG and GIF, 1.5x through MP4)."""
    from svgretarget.testing import scenario_error

    root, out, pngs = hop_png
    truth = hop_module.truth()
    err = {}
    specs = {"png": str(out / "png")}
    imageio = pytest.importorskip("imageio.v3")
    if not (out / "hop.gif").exists():
        imageio.imwrite(out / "hop.gif", np.stack(pngs), duration=80, loop=0)
    specs["gif"] = str(out / "hop.gif")
    try:
        import imageio.v2 as iio2
        import imageio_ffmpeg  # noqa: F401

        # macro_block_size 2: 400 x 300 is kept as it is (no resize to a multiple of 16)
        iio2.mimwrite(out / "hop.mp4", pngs, fps=12, macro_block_size=2, quality=9)
        specs["mp4"] = str(out / "hop.mp4")
    except ImportError:
        pass
    for name, frames in specs.items():
        _run_pair(root, out, frames, f"truth_{name}")
        err[name] = scenario_error(_outlines(out / f"out_truth_{name}"), truth).mean()
    err["svg"] = scenario_error(_outlines(out / "vector"), truth).mean()
    print("retarget error to the truth (% of diagonal): " + ", ".join(f"{k} {v:.4f}" for k, v in err.items()))
    assert err["png"] <= 1.25 * err["svg"] and err["gif"] <= 1.25 * err["svg"]
    if "mp4" in err:
        assert err["mp4"] <= 1.5 * err["svg"]


def test_image_files_are_decoded_and_traced_where_they_are_used(tmp_path, monkeypatch):
    # reading a folder of images decodes nothing: each file is decoded and traced when its
    # frame's parts are first asked for (in a worker, with several), as tracing it at once would
    import pickle

    from svgretarget.io import tracing
    from svgretarget.io.drawing import DeferredDrawing
    from svgretarget.stages.trace import TracedFrames

    for i, px in enumerate(moving_square(3)):
        Image.fromarray(px).save(tmp_path / f"f{i + 1:02d}.png")
    settings = TraceSettings()
    traced = []
    real = tracing.trace_pixels
    monkeypatch.setattr(tracing, "trace_pixels", lambda *a: traced.append(1) or real(*a))
    frames = list(TracedFrames(open_frames(str(tmp_path)), settings))
    assert traced == [] and all(isinstance(d, DeferredDrawing) for d in frames)
    assert len(pickle.dumps(frames)) < 2000  # paths travel, not pixels
    frames = pickle.loads(pickle.dumps(frames))
    at_once = [tracing.trace_frame(f, settings) for f in open_frames(str(tmp_path))]
    for a, b in zip(frames, at_once, strict=True):
        assert a.label == b.label and [p.label for p in a.parts] == [p.label for p in b.parts]
        assert all(np.array_equal(x, y) for pa, pb in zip(a.parts, b.parts) for x, y in zip(pa.contours, pb.contours))


def test_frames_of_one_clip_are_traced_as_they_are_read(tmp_path):
    # a GIF's frames are decoded in order: traced at once, a batch in flight holds outlines only
    from svgretarget.stages.trace import TracedFrames

    frames = moving_square(3)
    Image.fromarray(frames[0]).save(tmp_path / "c.gif", save_all=True,
                                    append_images=[Image.fromarray(f) for f in frames[1:]], duration=100)
    traced = list(TracedFrames(open_frames(str(tmp_path / "c.gif")), TraceSettings()))
    assert [type(d).__name__ for d in traced] == ["Drawing"] * 3
    assert all(len(d.parts) == 1 and not hasattr(d, "pixels") for d in traced)
