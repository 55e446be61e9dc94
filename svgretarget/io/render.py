"""Review renders: the retargeted frames as PNG files and as one video (MP4, WebM or GIF), each
frame drawn by resvg (``resvg-py``) or, without it, cairosvg; optionally source | result side by
side.

Determinism: the PNG files are the same bytes for the same frames (resvg's rasteriser, Pillow's
encoder, no time stamps). GIF (Pillow) is the same bytes too. MP4 (libx264) and WebM (libvpx-vp9)
are encoded by ffmpeg with one thread and ``-fflags +bitexact -flags +bitexact`` (no encoder
version or time in the container): the same bytes on one machine and ffmpeg build, not across
ffmpeg or codec versions.
"""

from __future__ import annotations

import importlib.util
import io
import os
import tempfile

import numpy as np

INSTALL = "pip install 'svgretarget[render]'"
VIDEO_SUFFIXES = (".mp4", ".webm", ".gif")


def _have(name: str) -> bool:
    try:
        return importlib.util.find_spec(name) is not None
    except (ImportError, ValueError):
        return False


def problems(video: str | None, png: str | None) -> list[str]:
    """One line per output key that cannot be written here (a missing package or a bad name)."""
    out = []
    wanted = [k for k, v in (("video", video), ("png", png)) if v]
    if not wanted:
        return out
    have_raster = _have("resvg_py") or _have("cairosvg")
    for key in wanted:
        if not have_raster or not _have("PIL"):
            out.append(f"output.{key}: needs resvg-py (or cairosvg) and Pillow to render frames: {INSTALL}")
    if video:
        ext = os.path.splitext(video)[1].lower()
        if ext not in VIDEO_SUFFIXES:
            out.append(f"output.video: {os.path.basename(video)}: expected a .mp4, .webm or .gif file name")
        elif ext != ".gif" and not (_have("imageio") and _have("imageio_ffmpeg")):
            out.append(f"output.video: {ext} needs imageio and imageio-ffmpeg: {INSTALL}")
    return out


def rasterise(svg: str) -> np.ndarray:
    """An SVG document drawn on white at its own size (one user unit a pixel when width and
    height match the viewBox): RGB uint8, shape (H, W, 3)."""
    from PIL import Image

    if _have("resvg_py"):
        import resvg_py

        png = bytes(resvg_py.svg_to_bytes(svg_string=svg, background="#ffffff", skip_system_fonts=True))
    else:
        import cairosvg

        png = cairosvg.svg2png(bytestring=svg.encode("utf-8"), background_color="white")
    with Image.open(io.BytesIO(png)) as im:
        return np.asarray(im.convert("RGB"))


def side_by_side(left: np.ndarray, right: np.ndarray, gap: int = 0) -> np.ndarray:
    """``left | right`` in one picture, the shorter padded with white at the bottom."""
    h = max(left.shape[0], right.shape[0])

    def pad(a):
        return np.pad(a, ((0, h - a.shape[0]), (0, 0), (0, 0)), constant_values=255)

    parts = [pad(left)] + ([np.full((h, gap, 3), 255, np.uint8)] if gap else []) + [pad(right)]
    return np.concatenate(parts, axis=1)


def png_bytes(img: np.ndarray) -> bytes:
    """PNG of an RGB image, the same bytes for the same pixels."""
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(img).save(buf, format="PNG", compress_level=6, optimize=False)
    return buf.getvalue()


class VideoWriter:
    """Frames appended one at a time to a temporary file beside nothing the user sees;
    :meth:`chunks` gives its bytes for the atomic write into place.

    MP4 and WebM are streamed to ffmpeg (memory stays flat); GIF holds the frames (Pillow writes
    a GIF at the end).
    """

    def __init__(self, path: str, fps: float, tmpdir: str):
        self.ext = os.path.splitext(path)[1].lower()
        self.fps = float(fps)
        self.tmp = os.path.join(tmpdir, "video" + self.ext)
        self.frames: list = []
        self.gen = None
        self.size = None
        self.count = 0

    def add(self, img: np.ndarray) -> None:
        if self.size is None:
            self.size = img.shape[:2]
        elif img.shape[:2] != self.size:
            img = img[: self.size[0], : self.size[1]]
            img = np.pad(img, ((0, self.size[0] - img.shape[0]), (0, self.size[1] - img.shape[1]), (0, 0)),
                         constant_values=255)
        self.count += 1
        if self.ext == ".gif":
            from PIL import Image

            self.frames.append(Image.fromarray(img).quantize(256, method=Image.Quantize.MEDIANCUT, dither=0))
            return
        # yuv420p wants even sizes: pad with white rather than let the encoder scale
        h, w = img.shape[:2]
        img = np.pad(img, ((0, h % 2), (0, w % 2), (0, 0)), constant_values=255)
        if self.gen is None:
            import imageio_ffmpeg

            codec = "libx264" if self.ext == ".mp4" else "libvpx-vp9"
            params = ["-threads", "1", "-fflags", "+bitexact", "-flags", "+bitexact", "-map_metadata", "-1"]
            if self.ext == ".webm":
                params += ["-row-mt", "0"]
            self.gen = imageio_ffmpeg.write_frames(self.tmp, (img.shape[1], img.shape[0]), fps=self.fps,
                                                   codec=codec, pix_fmt_out="yuv420p", macro_block_size=1,
                                                   quality=None, output_params=params + ["-crf", "18"],
                                                   ffmpeg_log_level="error")
            self.gen.send(None)
        self.gen.send(np.ascontiguousarray(img))

    def close(self) -> None:
        if self.ext == ".gif":
            if self.frames:
                self.frames[0].save(self.tmp, format="GIF", save_all=True, append_images=self.frames[1:],
                                    duration=max(1, round(1000 / self.fps)), loop=0, optimize=False)
            self.frames = []
        elif self.gen is not None:
            self.gen.close()
            self.gen = None

    def chunks(self, size: int = 1 << 20):
        with open(self.tmp, "rb") as fh:
            while True:
                block = fh.read(size)
                if not block:
                    return
                yield block


def temp_dir() -> tempfile.TemporaryDirectory:
    return tempfile.TemporaryDirectory(prefix="svgretarget-render-")
