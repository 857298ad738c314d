"""A self-contained HTML player: shapes embedded as JSON, an inline SVG, a few controls.

The page loads nothing: no external script, style, font or image, and a
Content-Security-Policy of ``default-src 'none'`` makes the browser refuse any
request it might otherwise make.  It works offline from ``file://``.

Opening the page with the fragment ``#selftest`` runs a short scripted check
(slider to 0, slider to the end, play for half a second) and writes the
results as JSON into ``<pre id="selftest">``, with the resources the page
loaded and any request the security policy blocked; the test suite reads it through
headless Chromium's ``--dump-dom``.
"""

from __future__ import annotations

import html
import json
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from shapemorph.io.frame_writer import Progress, frame_writer
from shapemorph.io.render import RenderOptions
from shapemorph.io.style import Style, layer_style, plan
from shapemorph.shape import Shape

__all__ = ["player_html", "player_iframe", "write_html"]

# Coordinates are stored as integers in units of max(width, height) / _QUANT pixels.
_QUANT = 10000
_SPEEDS = (0.25, 0.5, 1.0, 2.0, 4.0)

_TEMPLATE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta http-equiv="Content-Security-Policy" content="default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'">
<meta name="viewport" content="width=device-width, initial-scale=1">
<meta name="generator" content="shapemorph">
<title>{title}</title>
<style>
body {{ font: 14px system-ui, sans-serif; margin: 1em; color: #222; }}
#view {{ display: block; max-width: 100%; height: auto; border: 1px solid #ddd; }}
#controls {{ display: flex; gap: .75em; align-items: center; flex-wrap: wrap; margin-top: .5em; }}
#t {{ flex: 1 1 16em; }}
#tval {{ font-variant-numeric: tabular-nums; min-width: 5em; }}
</style>
</head>
<body>
<svg id="view" width="{width}" height="{height}" viewBox="0 0 {width} {height}" role="img" aria-label="{title}">
{background}<g id="shape"></g>
</svg>
<div id="controls">
<button id="play" type="button" aria-pressed="false">Play</button>
<input id="t" type="range" min="0" max="{last}" step="any" value="0" aria-label="frame">
<span id="tval">t = 0.000</span>
<label>speed <select id="speed">{speeds}</select></label>
<label>loop <select id="loop">
<option value="forward"{fwd}>forward</option><option value="pingpong"{png}>ping-pong</option>
</select></label>
</div>
<script type="application/json" id="data">{data}</script>
<script>
(function () {{
  "use strict";
  var D = JSON.parse(document.getElementById("data").textContent);
  var shape = document.getElementById("shape"), slider = document.getElementById("t");
  var N = D.frames.length, U = D.unit, NS = shape.namespaceURI;
  var playBtn = document.getElementById("play"), speedSel = document.getElementById("speed");
  var loopSel = document.getElementById("loop"), tval = document.getElementById("tval");
  // clock: frames played into the current cycle. Forward, a cycle holds N frames of 1/fps seconds each, the
  // last held for its own frame as in a GIF; ping-pong, the sweep there and back (and the sequence's own
  // length, D.cycle, where it was written as ping-pong: an odd one shows t = 0 twice).
  var pos = 0, clock = 0, playing = false, last = null, ticking = false, pending = null;
  var paths = D.layers.map(function (L) {{
    var el = document.createElementNS(NS, "path");
    el.setAttribute("class", "layer");
    el.setAttribute("fill-rule", "nonzero");
    el.setAttribute("stroke-linejoin", "round");
    el.setAttribute("stroke-linecap", L.cap);
    shape.appendChild(el);
    return el;
  }});

  function layerPath(L, i, s) {{
    var A = D.frames[i], B = s > 0 ? D.frames[i + 1] : A, out = [];
    for (var n = 0; n < L.contours.length; n++) {{
      var c = L.contours[n], a = A[c], b = B[c], mix = s > 0 && b.length === a.length, pts = [];
      if (s > 0 && !mix && s >= 0.5) a = b;
      for (var k = 0; k < a.length; k += 2) {{
        var x = a[k], y = a[k + 1];
        if (mix) {{ x += (b[k] - x) * s; y += (b[k + 1] - y) * s; }}
        pts.push((x * U).toFixed(2) + "," + (y * U).toFixed(2));
      }}
      out.push("M" + pts[0] + "L" + pts.slice(1).join(" ") + (L.closed ? "Z" : ""));
    }}
    return out.join("");
  }}
  function colour(a, b, s) {{
    if (!a || !b) return a || b;
    return [0, 1, 2, 3].map(function (k) {{ return a[k] + (b[k] - a[k]) * s; }});
  }}
  function paint(el, name, c) {{
    if (!c) {{ el.setAttribute(name, "none"); el.removeAttribute(name + "-opacity"); return; }}
    el.setAttribute(name, "rgb(" + c.slice(0, 3).map(function (v) {{ return Math.round(v * 255); }}).join(",") + ")");
    el.setAttribute(name + "-opacity", c[3].toFixed(4));
  }}
  function draw(i, s) {{
    for (var l = 0; l < D.layers.length; l++) {{
      var L = D.layers[l], S = L.styles, el = paths[l];
      var a = S[Math.min(i, S.length - 1)], b = S[Math.min(i + (s > 0 ? 1 : 0), S.length - 1)];
      el.setAttribute("d", layerPath(L, i, s));
      paint(el, "fill", colour(a[0], b[0], s));
      paint(el, "stroke", colour(a[1], b[1], s));
      el.setAttribute("stroke-width", (a[2] + (b[2] - a[2]) * s).toFixed(3));
    }}
  }}
  function pathAt(p) {{
    var i = Math.max(0, Math.min(N - 1, Math.floor(p))), s = p - i;
    if (i >= N - 1) {{ i = N - 1; s = 0; }}
    draw(i, s);
    return paths.map(function (el) {{ return el.getAttribute("d"); }}).join("");
  }}
  function show(p) {{
    pos = Math.max(0, Math.min(N - 1, p));
    pathAt(pos);
    slider.value = String(pos);
    var i = Math.min(N - 1, Math.floor(pos)), s = pos - i;
    var t = i < N - 1 ? D.ts[i] + (D.ts[i + 1] - D.ts[i]) * s : D.ts[N - 1];
    tval.textContent = "t = " + t.toFixed(3);
  }}
  function pingpong() {{ return loopSel.value === "pingpong"; }}
  function cycle() {{ return pingpong() ? Math.max(2 * (N - 1), D.cycle || 0) : N; }}
  function at(c) {{
    var end = N - 1;
    return pingpong() ? (c <= end ? c : Math.max(0, 2 * end - c)) : Math.min(c, end);
  }}
  function step(now) {{
    if (!playing) {{ ticking = false; return; }}
    if (last !== null && N > 1) {{
      clock = (clock + (now - last) / 1000 * D.fps * parseFloat(speedSel.value)) % cycle();
      show(at(clock));
    }}
    last = now;
    schedule();
  }}
  function schedule() {{
    // Animation frames pace playback; the timer keeps it going where they are
    // not delivered (some headless and embedded views). Whichever fires first wins.
    ticking = true;
    var token = {{}}, timer;
    pending = token;
    function once(now) {{
      if (pending !== token) return;
      pending = null; clearTimeout(timer);
      step(typeof now === "number" ? now : performance.now());
    }}
    requestAnimationFrame(once);
    timer = setTimeout(once, 50);
  }}
  function play() {{
    if (playing || N < 2) return;
    playing = true; last = null;
    playBtn.textContent = "Pause"; playBtn.setAttribute("aria-pressed", "true");
    if (!ticking) schedule();
  }}
  function pause() {{
    playing = false;
    playBtn.textContent = "Play"; playBtn.setAttribute("aria-pressed", "false");
  }}
  playBtn.addEventListener("click", function () {{ if (playing) pause(); else play(); }});
  slider.addEventListener("input", function () {{ clock = parseFloat(slider.value); show(clock); }});
  loopSel.addEventListener("change", function () {{ clock = pos; }});
  document.addEventListener("keydown", function (e) {{
    if (e.key === " " && e.target === document.body) {{ e.preventDefault(); playBtn.click(); }}
  }});
  show(0);
  window.shapemorph = {{
    show: function (p) {{ clock = Math.max(0, Math.min(N - 1, p)); show(clock); }},
    play: play, pause: pause, frames: N, seconds: function () {{ return cycle() / D.fps; }},
    path: function () {{ return paths.map(function (el) {{ return el.getAttribute("d"); }}).join(""); }}
  }};

  if (location.hash === "#selftest") {{
    var r = {{ violations: [] }};
    document.addEventListener("securitypolicyviolation", function (e) {{ r.violations.push(e.blockedURI); }});
    function setSlider(v) {{ slider.value = String(v); slider.dispatchEvent(new Event("input")); }}
    setSlider(0); r.first = window.shapemorph.path();
    setSlider(slider.max); r.last = window.shapemorph.path();
    setSlider(0);
    playBtn.click();
    var t0 = performance.now(); r.samples = [];
    var timer = setInterval(function () {{
      r.samples.push(window.shapemorph.path());
      if (r.samples.length === 5) {{
        clearInterval(timer);
        r.playing = playing; r.elapsed_ms = performance.now() - t0;
        playBtn.click(); r.paused = !playing;
        r.resources = performance.getEntriesByType("resource").map(function (e) {{ return e.name; }});
        var pre = document.createElement("pre");
        pre.id = "selftest"; pre.textContent = JSON.stringify(r);
        document.body.appendChild(pre);
      }}
    }}, 100);
  }}
}})();
</script>
</body>
</html>
"""


def _forward_part(ts: np.ndarray) -> int:
    """Length of the rising sweep if ``ts`` goes up then back down, else ``len(ts)``."""
    k = int(np.argmax(ts))
    d = np.diff(ts)
    if 0 < k < ts.size - 1 and (d[:k] >= 0).all() and (d[k:] <= 0).all():
        return k + 1
    return ts.size


def _style_row(style: Style) -> list:
    rnd = lambda c: None if c is None else [round(float(v), 4) for v in c]  # noqa: E731
    return [rnd(style.fill), rnd(style.stroke), round(float(style.stroke_width), 3)]


def player_html(shapes: Sequence[Shape], ts: ArrayLike, options: RenderOptions = RenderOptions(), *,
                progress: Callable[[int, int], None] | None = None, title: str = "shapemorph player") -> str:
    """The page :func:`write_html` writes, as a string."""
    drawing = plan(shapes, ts, options)
    times = drawing.scan.times
    n_keep = _forward_part(times)
    pingpong = n_keep < len(times)
    view, scan = drawing.view, drawing.scan
    width, height = options.size
    unit = max(width, height) / _QUANT
    encoded = []
    styles: list[list] = [[] for _ in drawing.layers]
    for i, shape in enumerate(shapes):
        if i >= n_keep:
            break
        encoded.append([
            np.rint(view.apply(c[::-1] if rev else c) / unit).astype(np.int64).ravel().tolist()
            for c, rev in zip(shape.contours, scan.reverse)
        ])
        for k, layer in enumerate(drawing.layers):
            styles[k].append(_style_row(layer_style(layer, shape, options, view.scale, scan)))
        if progress is not None:
            progress(i + 1, n_keep)
    layers = [
        {"contours": list(layer.contours), "closed": layer.filled, "cap": layer.cap,
         "styles": rows if any(r != rows[0] for r in rows) else rows[:1]}
        for layer, rows in zip(drawing.layers, styles)
    ]
    data = {
        "width": width,
        "height": height,
        "unit": unit,
        "fps": float(options.fps),
        "ts": [round(float(t), 6) for t in times[:n_keep]],
        **({"cycle": len(times)} if pingpong else {}),
        "frames": encoded,
        "layers": layers,
    }
    payload = json.dumps(data, separators=(",", ":")).replace("</", "<\\/")
    esc = lambda s: html.escape(str(s), quote=True)  # noqa: E731
    background = "" if options.transparent else (
        f'<rect width="{width}" height="{height}" fill="{esc(options.background)}"/>\n')
    speeds = "".join(
        f'<option value="{s:g}"{" selected" if s == 1.0 else ""}>{s:g}&times;</option>' for s in _SPEEDS
    )
    page = _TEMPLATE.format(
        title=html.escape(title),
        width=width,
        height=height,
        background=background,
        last=n_keep - 1,
        speeds=speeds,
        fwd="" if pingpong else " selected",
        png=" selected" if pingpong else "",
        data=payload,
    )
    return page


def player_iframe(page: str, options: RenderOptions) -> str:
    """``page`` in an ``<iframe srcdoc>``: inline in a notebook, isolated from every other player on the page.

    The frame is sandboxed (scripts only: its own opaque origin, no access
    to the notebook) and sized to the picture and the controls.
    """
    width, height = options.size
    return (f'<iframe class="shapemorph-player" title="shapemorph player" sandbox="allow-scripts" '
            f'width="{width + 40}" height="{height + 90}" style="border:0;max-width:100%" '
            f'srcdoc="{html.escape(page, quote=True)}"></iframe>')


def _encode_html(tmp: Path, shapes: Sequence[Shape], ts: ArrayLike, options: RenderOptions,
                 progress: Progress | None) -> None:
    """Write one self-contained HTML page that plays the morph (:func:`player_html`).

    The page holds an inline ``<svg>`` whose ``<g id="shape">`` shows the
    current frame, one ``<path class="layer">`` per layer (closed parts
    filled with the nonzero rule, open curves stroked; a contour shrunk to a
    point does not show, see :mod:`~shapemorph.io.style`), a slider ``#t`` over
    the frames (0 shows the first, its maximum the last; in between,
    neighbouring frames with equal vertex counts are blended, and so are
    their colours), a play/pause button ``#play``, a speed select ``#speed``
    and a loop select ``#loop`` (forward or ping-pong).  If ``ts`` rises and
    then falls (a ping-pong sequence from
    :func:`~shapemorph.io.render.frame_times`), only the rising sweep is
    stored and the player starts in ping-pong mode.  ``options.fps`` is the
    playback rate at speed 1, each frame shown for ``1 / fps`` seconds as in
    a GIF or MP4 of the same frames: played forward, ``T`` frames last
    ``T / fps`` seconds (the last one held for its frame before the first
    comes back); in ping-pong, a cycle lasts as long as the ping-pong
    sequence written (the sweep there and back).
    """
    tmp.write_text(player_html(shapes, ts, options, progress=progress), encoding="utf-8")


write_html = frame_writer(_encode_html)
