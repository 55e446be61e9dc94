"""A self-contained HTML preview: source and retargeted animation side by side, with play,
pause and a frame slider, the key poses below, and the fit error per frame. No external
scripts, styles or fonts: it works offline."""

from __future__ import annotations

import html
import json

import numpy as np

from ..core.contour import resample
from .svgout import OutPart, path_data
from .svgread import Page

_CSS = """
body{font:14px system-ui,sans-serif;margin:16px;color:#222;background:#fafafa}
h1{font-size:18px;margin:0 0 8px}
.row{display:flex;gap:16px;flex-wrap:wrap}
.panel{background:#fff;border:1px solid #ddd;border-radius:6px;padding:8px}
.panel h2{font-size:13px;margin:0 0 4px;color:#555;font-weight:600}
.stage svg{width:420px;height:auto;display:block}
.keys svg{width:120px;height:auto;display:block;border:1px solid #eee}
.controls{margin:12px 0;display:flex;gap:12px;align-items:center}
#slider{width:420px}
.err polyline{fill:none;stroke:#c0392b;stroke-width:1.5}
.rot polyline{fill:none;stroke:#2c6fbb;stroke-width:1.5}
.plots{display:flex;gap:16px;flex-wrap:wrap}
"""

_JS = """
(function(){
  var count = %(count)d, fps = %(fps)s, cur = 1, timer = null;
  var slider = document.getElementById('slider'), label = document.getElementById('label');
  var play = document.getElementById('play'), marker = document.getElementById('marker');
  var names = %(labels)s;
  function show(i){
    i = Math.max(1, Math.min(count, i|0));
    ['src','out'].forEach(function(side){
      var old = document.getElementById(side + '-' + cur), now = document.getElementById(side + '-' + i);
      if (old) old.setAttribute('display','none');
      if (now) now.setAttribute('display','inline');
    });
    cur = i; slider.value = i;
    label.textContent = 'frame ' + i + ' / ' + count + ' (' + names[i-1] + ')';
    [marker, document.getElementById('rot-marker'), document.getElementById('conf-marker')].forEach(function(m){
      if (!m) return;
      m.setAttribute('x1', i); m.setAttribute('x2', i); });
    document.body.setAttribute('data-frame', i);
  }
  slider.addEventListener('input', function(){ show(parseInt(slider.value, 10)); });
  play.addEventListener('click', function(){
    if (timer) { clearInterval(timer); timer = null; play.textContent = 'Play'; return; }
    play.textContent = 'Pause';
    timer = setInterval(function(){ show(cur %% count + 1); }, 1000 / fps);
  });
  window.svgretargetShow = show;
  show(1);
})();
"""


def _svg(page: Page, body: str, css_class: str = "") -> str:
    vb = page.viewbox or f"0 0 {page.width or 400} {page.height or 300}"
    return f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="{html.escape(vb)}" class="{css_class}">{body}</svg>'


def _paths(parts, precision: int) -> str:
    out = []
    for p in parts:
        style = ";".join(f"{k}:{v}" for k, v in p.style)
        out.append(f'<path d="{path_data(p.contours, precision, p.closed)}" style="{html.escape(style)}"/>')
    return "".join(out)


def drawing_parts(drawing, points: int = 160) -> list[OutPart]:
    """A read drawing as light output parts (each subpath resampled to ``points``) for display."""
    parts = []
    for p in drawing.parts:
        cs = tuple(resample(z, points) if c else z[:: max(1, len(z) // points)] for z, c in zip(p.contours, p.closed))
        parts.append(OutPart(p.label, cs, p.style, p.closed))
    return parts


def _plot(values: np.ndarray, lo: float, hi: float, css_class: str, marker: str, zero: bool = False) -> str:
    """A small line plot of one value per frame, scaled to ``[lo, hi]``, with a frame marker."""
    count = len(values)
    span = hi - lo if hi > lo else 1.0
    y = lambda v: 100 - 90 * (v - lo) / span  # noqa: E731
    pts = " ".join(f"{i + 1},{y(v):.2f}" for i, v in enumerate(values))
    axis = (f'<line x1="0.5" x2="{count + 0.5}" y1="{y(0.0):.2f}" y2="{y(0.0):.2f}" stroke="#bbb" stroke-width="1" '
            'vector-effect="non-scaling-stroke"/>') if zero and lo <= 0 <= hi else ""
    return (f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0.5 0 {count} 100" preserveAspectRatio="none" '
            f'width="420" height="80" class="{css_class}">{axis}<polyline points="{pts}" '
            f'vector-effect="non-scaling-stroke"/><line id="{marker}" x1="1" x2="1" y1="0" y2="100" stroke="#555" '
            f'stroke-width="1" vector-effect="non-scaling-stroke"/></svg>')


def preview_html(page: Page, source_frames: list, output_frames: list, source_keys: list, target_keys: list,
                 labels: list[str], errors: np.ndarray, fps: float, title: str, precision: int = 2,
                 rotation: np.ndarray | None = None, margin: np.ndarray | None = None) -> str:
    """The preview page. Frames and keys are lists of :class:`OutPart` lists; ``errors`` and
    ``rotation`` (radians, the fitted similarity's) have one value per frame. A rotation that
    jumps where the source turns smoothly is the first thing to look for: the target then lies
    on its side or stands on its head. ``margin`` (one per frame, as the motion's) is drawn
    clipped to 0..5: near 0, two orientations fit alike."""
    count = len(output_frames)
    src = "".join(f'<g id="src-{i + 1}" display="none">{_paths(f, precision)}</g>' for i, f in enumerate(source_frames))
    out = "".join(f'<g id="out-{i + 1}" display="none">{_paths(f, precision)}</g>' for i, f in enumerate(output_frames))
    keys = "".join(f'<div class="panel keys"><h2>key {i + 1}</h2>{_svg(page, _paths(s, precision))}'
                   f'{_svg(page, _paths(t, precision))}</div>' for i, (s, t) in enumerate(zip(source_keys, target_keys)))
    e = np.sqrt(np.clip(np.asarray(errors, dtype=float), 0, None)) * 100  # relative RMS, percent
    top = float(e.max()) if e.size and e.max() > 0 else 1.0
    plot = _plot(e, 0.0, top, "err", "marker")
    deg = np.degrees(np.unwrap(np.asarray(rotation if rotation is not None else np.zeros(count), dtype=float)))
    lo, hi = min(float(deg.min(initial=0.0)), -10.0), max(float(deg.max(initial=0.0)), 10.0)
    rot = _plot(deg, lo, hi, "rot", "rot-marker", zero=True)
    conf = ""
    if margin is not None and np.size(margin):
        from ..core.track import CHECK

        ahead = np.clip(np.nan_to_num(np.asarray(margin, dtype=float), posinf=5.0), 0.0, 5.0)
        conf = (f'<div class="panel"><h2>confidence per frame: the chosen orientation ahead of its rival '
                f'(0 to 5, check below {CHECK})</h2>{_plot(ahead, 0.0, 5.0, "conf", "conf-marker", zero=True)}</div>')
    js = _JS % {"count": count, "fps": json.dumps(float(fps)), "labels": json.dumps(list(labels))}
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{html.escape(title)}</title><style>{_CSS}</style></head><body>"
            f"<h1>{html.escape(title)}</h1>"
            f'<div class="row"><div class="panel stage"><h2>source</h2>{_svg(page, src)}</div>'
            f'<div class="panel stage"><h2>retargeted</h2>{_svg(page, out)}</div></div>'
            '<div class="controls"><button id="play" type="button">Play</button>'
            f'<input id="slider" type="range" min="1" max="{count}" value="1" step="1">'
            '<span id="label"></span></div>'
            f'<div class="plots"><div class="panel"><h2>fit error per frame (relative RMS of the descriptors, '
            f'max {top:.3f} %)</h2>{plot}</div>'
            f'<div class="panel"><h2>fitted rotation per frame ({lo:.0f} to {hi:.0f} deg, line at 0)</h2>{rot}</div>'
            f'{conf}</div>'
            f'<h2 style="font-size:14px">key poses (source above, target below)</h2><div class="row">{keys}</div>'
            f"<script>{js}</script></body></html>\n")
