"""Lottie output (``.lottie.json``, or zipped as dotLottie ``.lottie``): one shape layer, paths keyframed.

Lottie players blend each path vertex by vertex, linearly, between
keyframes.  shapemorph's in-betweens are not linear in the vertices, so the
frames are baked: keyframes are chosen among densely sampled true frames
(:data:`SAMPLES_PER_FRAME` per frame interval), greedily as far apart as
possible while the players' linear blend stays within
:data:`TOLERANCE_PX` pixels (at the output size) of every sample between
them.  Every keyframe holds every vertex (a path's vertex count never
changes).

Layout, following the Lottie specification 1.0 (plain JSON, no
dependency; the tests validate it against the specification's JSON schema
and play it in lottie-web): a composition of ``options.size`` at ``options.fps``, ``op`` =
the frame count (the same frames and duration as GIF or MP4); one shape
layer with one group per drawing layer of :mod:`~shapemorph.io.style`
(several ``sh`` paths filled together by one ``fl`` with the nonzero rule,
``r = 1``, so holes and overlapping parts come out as in every other
output; open curves in groups with a stroke only); a second shape layer
beneath for an opaque background.  Colours and widths that change are
keyframed at the same times.  Closed outlines are stroked with butt caps
and an open curve that shrinks to a point is not drawn there, as in every
output (:mod:`~shapemorph.io.style`); the samples where it starts or stops
being drawn are keyframes.

A ``.lottie`` file is the same animation in a dotLottie 2.0 container: a
zip holding ``manifest.json`` (the one animation's id and the generator)
and ``animations/shapemorph.json``, the ``.lottie.json`` document byte for
byte; the zip's entries carry a fixed date, so equal morphs give equal files.
"""

from __future__ import annotations

import json
import os
import zipfile
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from shapemorph.errors import InvalidShapeError
from shapemorph.io.atomic import atomic_path, check_output_path
from shapemorph.io.colour import as_rgba
from shapemorph.io.frame_writer import Progress, frame_writer
from shapemorph.io.render import RenderOptions, frame_time_at
from shapemorph.io.style import Layer, Plan, Style, layer_style, plan
from shapemorph.shape import Shape

__all__ = ["DOTLOTTIE_ANIMATION", "SAMPLES_PER_FRAME", "TOLERANCE_PX", "lottie_document", "select_keyframes",
           "write_dotlottie", "write_lottie", "write_morph_lottie"]

#: Largest distance, in output pixels, between a player's linear blend of two keyframes and a true frame.
TOLERANCE_PX = 0.5
#: True frames sampled per frame interval when keyframes are chosen from a morph.
SAMPLES_PER_FRAME = 4
_DIGITS = 3  # decimals of pixel coordinates in the file

#: The animation's id in a dotLottie file (``animations/<id>.json``).
DOTLOTTIE_ANIMATION = "shapemorph"
_ZIP_DATE = (1980, 1, 1, 0, 0, 0)  # the earliest date a zip entry holds: equal morphs, equal files

_CAPS = {"butt": 1, "round": 2}  # Lottie's line caps
_LINEAR_OUT = {"x": 0, "y": 0}
_LINEAR_IN = {"x": 1, "y": 1}


def _segment_ok(uv: np.ndarray, a: int, b: int, tol: float) -> bool:
    if b - a < 2:
        return True
    w = (np.arange(a + 1, b) - a) / (b - a)
    blend = (1.0 - w)[:, None, None] * uv[a] + w[:, None, None] * uv[b]
    err = blend - uv[a + 1 : b]
    return bool(np.einsum("ijk,ijk->ij", err, err).max() <= tol * tol)


def select_keyframes(uv: np.ndarray, tol: float = TOLERANCE_PX, forced=()) -> np.ndarray:  # noqa: ANN001
    """Indices of the samples to keep as keyframes so that blending between them stays within ``tol``.

    Greedy: from each keyframe, the furthest sample whose linear blend with
    it reproduces every sample in between within ``tol`` (found by doubling,
    then bisection) becomes the next keyframe.  The first and last samples
    are always kept, and so are the ``forced`` ones (the greedy search then
    runs between them).

    Parameters
    ----------
    uv : (S, M, 2) ndarray
        Every vertex of every sample, in pixels, at evenly spaced positions
        (the blend weights follow the sample index).
    tol : float
        Largest allowed distance, in pixels.
    forced : iterable of int, optional
        Samples that must be keyframes.

    Returns
    -------
    (K,) ndarray of int
        Increasing sample indices, ``0`` and ``S - 1`` included.
    """
    s = uv.shape[0]
    stops = sorted({0, s - 1, *(int(j) for j in forced if 0 <= j < s)})
    keep = [0]
    for a, b in zip(stops, stops[1:]):
        keep.extend((_greedy_keyframes(uv[a : b + 1], tol)[1:] + a).tolist())
    return np.array(keep, dtype=np.int64)


def _greedy_keyframes(uv: np.ndarray, tol: float) -> np.ndarray:
    """:func:`select_keyframes` of samples with no forced keyframe."""
    s = uv.shape[0]
    keep = [0]
    a = 0
    while a < s - 1:
        step, good = 1, a + 1
        while a + 2 * step <= s - 1 and _segment_ok(uv, a, a + 2 * step, tol):
            step *= 2
            good = a + step
        lo, hi = good, min(a + 2 * step, s - 1)
        if hi > lo and _segment_ok(uv, a, hi, tol):
            lo = hi
        while hi - lo > 1:  # bisection between a valid end and an invalid one
            mid = (lo + hi) // 2
            if _segment_ok(uv, a, mid, tol):
                lo = mid
            else:
                hi = mid
        keep.append(lo)
        a = lo
    return np.array(keep, dtype=np.int64)


def _round(a: np.ndarray) -> list:
    return np.round(a, _DIGITS).tolist()


def _bezier(uv: np.ndarray, closed: bool) -> dict:
    zeros = [[0, 0]] * len(uv)
    return {"c": bool(closed), "v": _round(uv), "i": zeros, "o": zeros}


def _animated(values: list, positions: np.ndarray, wrap: Callable) -> dict:
    if all(v == values[0] for v in values):
        return {"a": 0, "k": values[0]}
    keys = [{"t": float(f), "s": wrap(v), "i": dict(_LINEAR_IN), "o": dict(_LINEAR_OUT)} for f, v in
            zip(positions[:-1], values[:-1])]
    keys.append({"t": float(positions[-1]), "s": wrap(values[-1])})
    return {"a": 1, "k": keys}


def _colour_props(colours: list, positions: np.ndarray) -> tuple[dict, dict]:
    rgb = [[round(float(v), 4) for v in c[:3]] + [1] if c is not None else [0, 0, 0, 1] for c in colours]
    alpha = [round(100.0 * float(c[3]), 3) if c is not None else 0.0 for c in colours]
    colour_prop = _animated(rgb, positions, lambda v: v)
    opacity = _animated(alpha, positions, lambda v: [v])
    return colour_prop, opacity


def _transform(group: bool) -> dict:
    dims = [0, 0] if group else [0, 0, 0]
    scale = [100, 100] if group else [100, 100, 100]
    tr = {"a": {"a": 0, "k": dims}, "p": {"a": 0, "k": dims}, "s": {"a": 0, "k": scale},
          "r": {"a": 0, "k": 0}, "o": {"a": 0, "k": 100}}
    if group:
        tr.update(ty="tr", sk={"a": 0, "k": 0}, sa={"a": 0, "k": 0})
    return tr


def _shape_layer(index: int, name: str, groups: list, n_frames: int) -> dict:
    return {"ddd": 0, "ind": index, "ty": 4, "nm": name, "sr": 1, "ks": _transform(False), "ao": 0,
            "shapes": groups, "ip": 0, "op": n_frames, "st": 0, "bm": 0}


def _group(k: int, paths: list, styles: list[Style], positions: np.ndarray, layer: Layer) -> dict:
    filled = layer.filled
    items = list(paths)
    # Earlier items are drawn on top: the stroke comes before the fill, so it is painted over it.
    if any(s.stroke is not None for s in styles):
        colour, opacity = _colour_props([s.stroke for s in styles], positions)
        width = _animated([round(float(s.stroke_width), 3) for s in styles], positions, lambda v: [v])
        items.append({"ty": "st", "nm": "stroke", "c": colour, "o": opacity, "w": width, "lc": _CAPS[layer.cap], "lj": 2,
                      "ml": 4})
    if filled and any(s.fill is not None for s in styles):
        colour, opacity = _colour_props([s.fill for s in styles], positions)
        items.append({"ty": "fl", "nm": "fill", "c": colour, "o": opacity, "r": 1})
    items.append(_transform(True))
    return {"ty": "gr", "nm": f"layer {k}", "np": len(items), "it": items}


def _shown_or_not(samples: Sequence[Shape], drawing: Plan) -> list[int]:
    """The samples on either side of each change between an open curve drawn and shrunk to a point (not drawn).

    Kept as keyframes, they confine the curve's fade to one sample interval:
    a layer's style is blended between keyframes like its paths.
    """
    scan = drawing.scan
    curves = [layer.contours for layer in drawing.layers
              if not layer.filled and all(scan.points[c] for c in layer.contours)]
    if not curves:
        return []
    hidden = np.array([[all(scan.is_point(s.contours[c]) for c in members) for members in curves] for s in samples])
    changes = np.flatnonzero((hidden[1:] != hidden[:-1]).any(axis=1))
    return sorted({*changes.tolist(), *(changes + 1).tolist()})


def lottie_document(samples: Sequence[Shape], positions: ArrayLike, n_frames: int, drawing: Plan,
                    options: RenderOptions, *, tol: float = TOLERANCE_PX) -> dict:
    """The Lottie animation of ``samples`` (true frames at fractional frame ``positions``).

    Parameters
    ----------
    samples : sequence of Shape
        True frames, evenly spaced in frame position, the first at 0 and the
        last at ``n_frames - 1``.
    positions : (S,) array_like
        Frame position of each sample.
    n_frames : int
        Frames of the animation (its ``op``).
    drawing : Plan
        Framing and layers of the samples.
    options : RenderOptions
    tol : float, optional
        Keyframe tolerance in pixels, see :func:`select_keyframes`.

    Returns
    -------
    dict
        The JSON document.

    Raises
    ------
    InvalidShapeError
        If a contour's vertex count changes between samples.
    """
    positions = np.asarray(positions, dtype=np.float64)
    counts = [len(c) for c in samples[0].contours]
    for i, shape in enumerate(samples):
        if [len(c) for c in shape.contours] != counts:
            raise InvalidShapeError(f"frame {i}: Lottie paths need the same vertex count in every frame")
    view, scan = drawing.view, drawing.scan
    oriented = [np.concatenate([view.apply(c[::-1] if rev else c) for c, rev in zip(s.contours, scan.reverse)])
                for s in samples]
    uv = np.stack(oriented)
    keys = select_keyframes(uv, tol, _shown_or_not(samples, drawing))
    kept = positions[keys]
    splits = np.concatenate([[0], np.cumsum(counts)])
    groups = []
    for k, layer in enumerate(drawing.layers):
        paths = []
        for c in layer.contours:
            beziers = [_bezier(uv[j, splits[c] : splits[c + 1]], layer.filled) for j in keys]
            prop = _animated(beziers, kept, lambda v: [v]) if len(beziers) > 1 else {"a": 0, "k": beziers[0]}
            paths.append({"ty": "sh", "nm": f"contour {c}", "ks": prop})
        styles = [layer_style(layer, samples[j], options, view.scale, scan) for j in keys]
        groups.append(_group(k, paths, styles, kept, layer))
    width, height = options.size
    layers = [_shape_layer(1, "shapemorph", groups[::-1], n_frames)]  # first item is drawn on top
    if not options.transparent:
        bg = as_rgba(options.background, name="background")
        rect = np.array([[0, 0], [width, 0], [width, height], [0, height]], dtype=np.float64)
        colour, opacity = _colour_props([bg], kept[:1])
        items = [{"ty": "sh", "nm": "background", "ks": {"a": 0, "k": _bezier(rect, True)}},
                 {"ty": "fl", "nm": "fill", "c": colour, "o": opacity, "r": 1}, _transform(True)]
        layers.append(_shape_layer(2, "background", [{"ty": "gr", "nm": "background", "np": 3, "it": items}],
                                   n_frames))
    return {"v": "5.7.0", "ver": 10000, "nm": "shapemorph", "fr": float(options.fps), "ip": 0, "op": int(n_frames),
            "w": int(width), "h": int(height), "ddd": 0, "assets": [], "layers": layers}


def _json_text(document: dict) -> str:
    return json.dumps(document, separators=(",", ":"), allow_nan=False) + "\n"


def _dump(tmp: Path, document: dict, zipped: bool = False) -> None:
    """Write the document as ``.lottie.json``, or ``zipped`` in a dotLottie container."""
    if not zipped:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(_json_text(document))
        return
    manifest = {"version": "2", "generator": "shapemorph", "animations": [{"id": DOTLOTTIE_ANIMATION}]}
    with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for name, text in (("manifest.json", _json_text(manifest)),
                           (f"animations/{DOTLOTTIE_ANIMATION}.json", _json_text(document))):
            entry = zipfile.ZipInfo(name, date_time=_ZIP_DATE)
            entry.external_attr = 0o644 << 16  # rw-r--r-- once unpacked
            zf.writestr(entry, text, compress_type=zipfile.ZIP_DEFLATED)


def _encode(tmp: Path, shapes: Sequence[Shape], ts: ArrayLike, options: RenderOptions,
            progress: Progress | None, zipped: bool) -> None:
    frames = list(shapes)
    drawing = plan(frames, ts, options)
    n = drawing.scan.n_frames
    _dump(tmp, lottie_document(frames, np.arange(n, dtype=np.float64), n, drawing, options), zipped)
    if progress is not None:
        progress(n, n)


def _encode_lottie(tmp: Path, shapes: Sequence[Shape], ts: ArrayLike, options: RenderOptions,
                   progress: Progress | None) -> None:
    """Write given frames as a Lottie animation (``.lottie.json``), one frame per ``1 / fps`` seconds.

    The frames are the true frames: keyframes are the fewest of them whose
    blend reproduces all others within :data:`TOLERANCE_PX`.  A morph is
    better written by :func:`write_morph_lottie`, which samples between
    frames too.
    """
    _encode(tmp, shapes, ts, options, progress, zipped=False)


def _encode_dotlottie(tmp: Path, shapes: Sequence[Shape], ts: ArrayLike, options: RenderOptions,
                      progress: Progress | None) -> None:
    """Write given frames as the Lottie output does, in a dotLottie container (``.lottie``)."""
    _encode(tmp, shapes, ts, options, progress, zipped=True)


write_lottie = frame_writer(_encode_lottie)
write_dotlottie = frame_writer(_encode_dotlottie)


def write_morph_lottie(
    path: str | os.PathLike[str],
    morph,
    n_frames: int,
    *,
    easing: str = "linear",
    loop: str = "forward",
    options: RenderOptions = RenderOptions(),
    tol: float = TOLERANCE_PX,
    progress: Callable[[int, int], None] | None = None,
    zipped: bool = False,
) -> Path:
    """Write a morph as a Lottie animation of ``n_frames`` frames at ``options.fps``.

    The morph is sampled :data:`SAMPLES_PER_FRAME` times per frame interval
    (times from :func:`~shapemorph.io.render.frame_time_at`, so easing and
    ping-pong are baked in) and keyframes are chosen among the samples by
    :func:`select_keyframes` with tolerance ``tol`` pixels.  ``zipped``:
    in a dotLottie container (``.lottie``).

    Returns
    -------
    Path
    """
    check_output_path(path)
    n = int(n_frames)
    positions = np.linspace(0.0, n - 1, max(1, SAMPLES_PER_FRAME * (n - 1) + 1))
    ts = frame_time_at(positions, n, easing, loop)
    samples = morph.shapes(ts)
    drawing = plan(samples, ts, options)
    with atomic_path(path) as tmp:
        _dump(tmp, lottie_document(samples, positions, n, drawing, options, tol=tol), zipped)
    if progress is not None:
        progress(n, n)
    return Path(path)
