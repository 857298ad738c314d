"""The studio's local server: one page, and a small JSON API over the public library.

The server listens on 127.0.0.1 only and answers requests whose ``Host`` is
that address (or ``localhost``) at its own port, so that no other machine
and no web page under another name can reach it; it writes files only into
its export folder.  The page holds the pins and settings and sends them with
every request; the server keeps the two shapes.

API (JSON in, JSON out; every answer is ``{"ok": true, ...}`` or
``{"ok": false, "error": "one line"}``):

``GET /api/shapes``
    Both shapes, their names and the pins they brought (SVG pin circles), the
    export formats, and the library's choices and defaults the page's menus
    offer (``"choices"``: ``method``, ``rotation``; ``"defaults"``:
    ``method``, ``rotation``, ``mirror``).
``POST /api/morph`` ``{"pins", "weights", "smooth", "matcher", "method", "rotation", "mirror", "frames", "contour_pairs"}``
    The morph: frames, feature points, matched pairs and pins (snapped).
    A setting left out takes the library's default.
``POST /api/export`` the same settings plus ``{"format", "name"}``
    Writes ``name`` with the format's extension into the export folder.
``POST /api/load`` ``{"side", "name", "data"}`` (base64 file contents)
    Replaces one shape by the file.
"""

from __future__ import annotations

import base64
import json
import re
import tempfile
import threading
import warnings
from dataclasses import replace
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib import resources
from pathlib import Path

import numpy as np

import shapemorph
from shapemorph.correspond.prior import ROTATION_MODES
from shapemorph.errors import ShapemorphError
from shapemorph.layout import even_times

__all__ = ["EXPORT_FORMATS", "Studio"]

#: Export format -> (file suffix, keyword arguments of Morph.save).
EXPORT_FORMATS: dict[str, tuple[str, dict]] = {
    "json": (".json", {}),
    "svg": (".svg", {}),
    "svg-animated": (".svg", {"animate": True}),
    "gif": (".gif", {}),
    "apng": (".png", {"fmt": "apng"}),
    "mp4": (".mp4", {}),
    "html": (".html", {}),
    "frames": ("/", {}),
}
_MAX_BODY = 64 * 2**20
_MAX_FRAMES = 400
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,80}$")
# The menus' entries and first choices: the library's own.
_CHOICES = {"matcher": ("default", "paper"), "method": shapemorph.METHODS, "rotation": ROTATION_MODES}
_DEFAULTS = {"matcher": shapemorph.MatchParams().matcher, "method": shapemorph.DEFAULT_METHOD,
             "rotation": shapemorph.MatchParams().rotation, "mirror": shapemorph.MatchParams().mirror}


class _Refused(Exception):
    """A request the studio answers with a message (bad settings, a file it cannot read...)."""


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def _shape_data(shape: shapemorph.Shape) -> dict:
    return {"name": Path(shape.name).name, "contours": [c.ravel().tolist() for c in shape.contours],
            "holes": list(shape.holes), "closed": list(shape.closed)}


def _number(value, name: str, low: float = 0.0) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value) or value < low:
        raise _Refused(f"{name} must be a number of at least {low:g}, got {value!r}")
    return float(value)


def _settings(body: dict) -> tuple[dict, int]:
    """``morph()`` keyword arguments and the frame count from a request."""
    options: dict = {}
    weights = body.get("weights", [1.0, 0.0, 0.0])
    if not isinstance(weights, list) or len(weights) != 3:
        raise _Refused("weights must be three numbers (appearance, orientation, size)")
    options["weights"] = tuple(_number(w, "each weight") for w in weights)
    smooth = body.get("smooth")
    options["smooth"] = smooth if smooth in (None, "auto") else _number(smooth, "smoothing sigma")
    for key, allowed in _CHOICES.items():
        value = body.get(key, _DEFAULTS[key])
        if value not in allowed:
            raise _Refused(f"{key} must be one of {', '.join(allowed)}, got {value!r}")
        options[key] = value
    mirror = body.get("mirror", _DEFAULTS["mirror"])
    if not isinstance(mirror, bool):
        raise _Refused(f"mirror must be true or false, got {mirror!r}")
    options["mirror"] = mirror
    pins = body.get("pins", [])
    try:
        options["pins"] = [((float(a[0]), float(a[1])), (float(b[0]), float(b[1]))) for a, b in pins]
    except (TypeError, ValueError, IndexError):
        raise _Refused("pins must be a list of [[x0, y0], [x1, y1]]") from None
    pairs = str(body.get("contour_pairs") or "").strip()
    if pairs:
        try:
            options["contour_pairs"] = [tuple(int(v) for v in item.split(":")) for item in pairs.split(",")]
        except ValueError:
            raise _Refused(f"contour pairs must read like 0:0,1:2 (source:target, -1 for none), got {pairs!r}") from None
        if any(len(p) != 2 for p in options["contour_pairs"]):
            raise _Refused(f"contour pairs must read like 0:0,1:2, got {pairs!r}")
    frames = body.get("frames", 24)
    if isinstance(frames, bool) or not isinstance(frames, int) or not 2 <= frames <= _MAX_FRAMES:
        raise _Refused(f"frames must be a whole number from 2 to {_MAX_FRAMES}, got {frames!r}")
    return options, frames


def _morph_data(m: shapemorph.Morph, n_frames: int) -> dict:
    ts = even_times(n_frames)
    lay = m.layout
    features, pairs = {"source": [], "target": []}, []
    for corr in m.correspondences:
        if corr is None:
            continue
        features["source"] += corr.source.points[corr.source_features].tolist()
        features["target"] += corr.target.points[corr.target_features].tolist()
        pairs += [[corr.source.points[i].tolist(), corr.target.points[j].tolist()] for i, j in corr.pairs]
    return {
        "ts": ts.tolist(),
        "frames": [[c.ravel().tolist() for c in lay.contours(f)] for f in m.frames(ts)],
        "holes": list(lay.holes),
        "features": features,
        "pairs": pairs,
        "pins": [p.as_dict() for p in m.pins],
        "contour_pairs": [list(p) for p in m.contour_pairs],
        "n_vertices": m.n_vertices,
    }


class Studio:
    """The studio server for two shapes; :attr:`url` is its page.

    Parameters
    ----------
    source, target : Shape
        Their named pin points (SVG pin circles) become the page's first
        pins, which the user may then remove like any other.
    pins : sequence of ((x0, y0), (x1, y1)), optional
        More first pins.
    out_dir : path, optional
        Where exports are written.
    port : int, optional
        0 (default) takes any free port.
    read_options : dict, optional
        Keyword arguments of :func:`shapemorph.read` for files loaded from the page.
    """

    def __init__(self, source: shapemorph.Shape, target: shapemorph.Shape, *, pins=(), out_dir=".", port: int = 0,
                 read_options: dict | None = None) -> None:
        self.out_dir = Path(out_dir)
        self._read_options = {k: v for k, v in (read_options or {}).items() if v is not None}
        self._lock = threading.Lock()
        self._shapes: dict[str, shapemorph.Shape] = {}
        self._first_pins: list = [[list(map(float, a)), list(map(float, b))] for a, b in pins]
        self._first_pins += self._take_named_pins(source, target)
        self._written: dict[str, Path] = {}
        self._page = resources.files("shapemorph.studio").joinpath("studio.html").read_text(encoding="utf-8")
        self._server = ThreadingHTTPServer(("127.0.0.1", int(port)), _handler(self))
        self._server.daemon_threads = True
        self.port = int(self._server.server_address[1])
        self.url = f"http://127.0.0.1:{self.port}/"
        self._thread: threading.Thread | None = None

    def _take_named_pins(self, source: shapemorph.Shape, target: shapemorph.Shape) -> list:
        """Store the shapes without their named pins, and return those that pair as plain pins."""
        self._named = {"source": source.pin_points, "target": target.pin_points}
        theirs = dict(target.pin_points)
        found = [[list(p), list(theirs[name])] for name, p in source.pin_points if name in theirs]
        self._shapes = {"source": replace(source, pin_points=()), "target": replace(target, pin_points=())}
        return found

    # -- running ----------------------------------------------------------------
    def serve_forever(self) -> None:
        """Answer requests until :meth:`close` (or Ctrl-C)."""
        self._server.serve_forever()

    def start(self) -> "Studio":
        """Answer requests on a background thread; returns self."""
        self._thread = threading.Thread(target=self._server.serve_forever, name="shapemorph-studio", daemon=True)
        self._thread.start()
        return self

    def close(self) -> None:
        """Stop answering and free the port."""
        if self._thread is not None:
            self._server.shutdown()
            self._thread.join()
            self._thread = None
        self._server.server_close()

    # -- the API ----------------------------------------------------------------
    def _morph(self, body: dict) -> tuple[shapemorph.Morph, int, list[str]]:
        """The morph the settings ask for, its frame count, and its warnings as one-line notes."""
        options, frames = _settings(body)
        with self._lock:
            src, tgt = self._shapes["source"], self._shapes["target"]
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", shapemorph.ShapemorphWarning)
            m = shapemorph.morph(src, tgt, **options)
        return m, frames, list(dict.fromkeys(_one_line(w.message) for w in caught))

    def api(self, route: str, body: dict) -> dict:
        """The answer to one API call (what the page receives as JSON)."""
        if route == "shapes":
            with self._lock:
                shapes = {side: _shape_data(s) for side, s in self._shapes.items()}
            return {**shapes, "pins": self._first_pins, "formats": list(EXPORT_FORMATS),
                    "choices": {k: list(v) for k, v in _CHOICES.items()}, "defaults": dict(_DEFAULTS)}
        if route == "morph":
            m, frames, notes = self._morph(body)
            return {**_morph_data(m, frames), "warnings": notes}
        if route == "export":
            return self._export(body)
        if route == "load":
            return self._load(body)
        raise _Refused(f"no such request: {route}")

    def _export(self, body: dict) -> dict:
        fmt, name = body.get("format"), str(body.get("name") or "morph")
        if fmt not in EXPORT_FORMATS:
            raise _Refused(f"format must be one of {', '.join(EXPORT_FORMATS)}, got {fmt!r}")
        suffix, save_options = EXPORT_FORMATS[fmt]
        stem = name[: -len(suffix)] if suffix != "/" and name.lower().endswith(suffix) else name
        if not _NAME.match(stem):
            raise _Refused(f"name it with letters, digits, '.', '_' or '-' only, got {name!r}")
        m, frames, _ = self._morph(body)
        path = self.out_dir / (stem + ("" if suffix == "/" else suffix))
        target = str(path) + ("/" if suffix == "/" else "")
        if suffix == "/":
            path.mkdir(exist_ok=True)
        written = Path(m.save(target, frames=frames, **save_options))
        key = written.name
        self._written[key] = written
        size = sum(f.stat().st_size for f in written.iterdir()) if written.is_dir() else written.stat().st_size
        return {"path": str(written.resolve()), "bytes": size,
                "url": None if written.is_dir() else f"/exports/{key}"}

    def _load(self, body: dict) -> dict:
        side, name = body.get("side"), Path(str(body.get("name") or "")).name
        if side not in ("source", "target"):
            raise _Refused("side must be 'source' or 'target'")
        try:
            data = base64.b64decode(str(body.get("data", "")), validate=True)
        except ValueError:
            raise _Refused(f"{name}: the upload is damaged") from None
        with tempfile.TemporaryDirectory(prefix="shapemorph-studio-") as tmp:
            path = Path(tmp) / (name or "shape")
            path.write_bytes(data)
            try:
                shape = shapemorph.read(str(path), **self._read_options)
            except (ShapemorphError, ValueError, OSError) as exc:
                raise _Refused(_one_line(exc).replace(str(path), name)) from None
        shape = replace(shape, name=name)
        with self._lock:
            self._shapes[side] = replace(shape, pin_points=())
            self._named[side] = shape.pin_points
            named = dict(self._named)
        mine, theirs = dict(named["source"]), dict(named["target"])
        return {"shape": _shape_data(shape), "side": side,
                "pins": [[list(p), list(theirs[n])] for n, p in mine.items() if n in theirs]}

    def exported(self, name: str) -> Path | None:
        """A file this studio wrote, by name."""
        return self._written.get(name)


def _handler(studio: Studio):
    allowed_hosts = ("127.0.0.1:{}", "localhost:{}")

    class Handler(BaseHTTPRequestHandler):
        server_version = "shapemorph-studio"

        def log_message(self, format, *args):  # noqa: A002 - the signature of the base class
            pass

        def _host_ok(self) -> bool:
            host = self.headers.get("Host", "")
            ok = {h.format(studio.port) for h in allowed_hosts}
            origin = self.headers.get("Origin")
            return host in ok and (origin is None or origin in {f"http://{h}" for h in ok})

        def _send(self, status: int, body: bytes, kind: str, extra: dict | None = None) -> None:
            self.send_response(status)
            self.send_header("Content-Type", kind)
            self.send_header("Content-Length", str(len(body)))
            self.send_header("Cache-Control", "no-store")
            self.send_header("X-Content-Type-Options", "nosniff")
            for k, v in (extra or {}).items():
                self.send_header(k, v)
            self.end_headers()
            self.wfile.write(body)

        def _json(self, doc: dict, status: int = HTTPStatus.OK) -> None:
            self._send(status, json.dumps(doc, allow_nan=False).encode("utf-8"), "application/json")

        def do_GET(self) -> None:  # noqa: N802 - the name http.server calls
            if not self._host_ok():
                return self._send(HTTPStatus.FORBIDDEN, b"forbidden", "text/plain")
            if self.path in ("/", "/index.html"):
                return self._send(HTTPStatus.OK, studio._page.encode("utf-8"), "text/html; charset=utf-8")
            if self.path == "/api/shapes":
                return self._answer("shapes", {})
            if self.path.startswith("/exports/"):
                found = studio.exported(self.path[len("/exports/"):])
                if found is not None and found.is_file():
                    return self._send(HTTPStatus.OK, found.read_bytes(), "application/octet-stream",
                                      {"Content-Disposition": f'attachment; filename="{found.name}"'})
            self._send(HTTPStatus.NOT_FOUND, b"not found", "text/plain")

        def do_POST(self) -> None:  # noqa: N802
            if not self._host_ok():
                return self._send(HTTPStatus.FORBIDDEN, b"forbidden", "text/plain")
            if not self.headers.get("Content-Type", "").startswith("application/json"):
                return self._json({"ok": False, "error": "requests must be JSON"}, HTTPStatus.UNSUPPORTED_MEDIA_TYPE)
            length = int(self.headers.get("Content-Length") or 0)
            if length > _MAX_BODY:
                return self._json({"ok": False, "error": f"the request is larger than {_MAX_BODY // 2**20} MiB"})
            try:
                body = json.loads(self.rfile.read(length) or b"{}")
            except ValueError:
                return self._json({"ok": False, "error": "the request is not JSON"})
            route = self.path.removeprefix("/api/")
            self._answer(route, body if isinstance(body, dict) else {})

        def _answer(self, route: str, body: dict) -> None:
            try:
                doc = {"ok": True, **studio.api(route, body)}
            except (_Refused, ShapemorphError, ValueError, OSError, MemoryError) as exc:
                doc = {"ok": False, "error": _one_line(exc)}
            except Exception as exc:  # never a traceback on the page
                doc = {"ok": False, "error": f"internal error: {type(exc).__name__}: {_one_line(exc)}"}
            self._json(doc)

    return Handler
