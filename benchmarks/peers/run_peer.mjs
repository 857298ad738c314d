// Run the JavaScript morphing libraries that shapemorph's benchmarks compare against.
//
//   node run_peer.mjs JOBS.json            one JSON line per job on stdout
//   node run_peer.mjs --serve              one job per line on stdin, one result line each
//   node run_peer.mjs --peer flubber --source A.json --target B.json --out FRAMES.json
//                     [--options '{"maxSegmentLength": 2}'] [--frames 101] [--repeat 1]
//
// JOBS.json is {"jobs": [{"label", "peer", "options", "source", "target", "ts", "repeat", "out"}]}
// (optional: "warmup", untimed runs first; "collect": false, timings only)
// with "source"/"target" either a point list [[x, y], ...] or a path to a JSON file
// ({"contours": [[[x, y], ...], ...]} or a bare point list; the first contour is used).
// "out" (optional) receives the frames in the contract of `shapemorph morph`:
// {"frames": [{"t": t, "contours": [[[x, y], ...]]}, ...], "peer", "options", "setup_ms", "frames_ms"}.
//
// Coordinates are y-up in the JSON (as in shapemorph) and y-down for the libraries (as in SVG);
// the flip happens here, on reading and on writing, and nowhere else.
//
// Timing: set-up = building the interpolator from the inputs in the library's own input form
// (path strings, or point arrays for flubber), parsing included; frames = evaluating it at
// every t, in the library's cheapest output form (point arrays for flubber, the raw path for
// GSAP, path strings for polymorph and d3-interpolate-path, which return nothing else).
// Converting that output to points for the JSON is not timed.  With repeat > 1 untimed
// warm-up runs go first and the medians are reported (each run's times too: setup_runs_ms, frames_runs_ms).

import { readFileSync, writeFileSync } from "node:fs";
import { performance } from "node:perf_hooks";
import { createInterface } from "node:readline";

import flubber from "flubber";
import { interpolatePath } from "d3-interpolate-path";
import polymorph from "polymorph-js";
import { gsap } from "gsap/gsap-core.js";
import { MorphSVGPlugin } from "gsap/MorphSVGPlugin.js";

// -- a minimal DOM for MorphSVGPlugin ---------------------------------------------------------
// The plugin reads `document` when it is registered and `window.getComputedStyle(target)` to
// decide whether the path is filled; the target needs only attributes.  gsap-core (without
// CSSPlugin) then animates a fake <path> exactly as it would a real one.
globalThis.document ??= { querySelector: () => null, querySelectorAll: () => [] };
globalThis.window ??= { getComputedStyle: () => ({ fill: "rgb(0, 0, 0)", fillRule: "nonzero" }) };
gsap.registerPlugin(MorphSVGPlugin);

function fakePath(d) {
  const attrs = new Map([["d", d]]);
  return {
    nodeType: 1,
    nodeName: "path",
    tagName: "path",
    getAttribute: (name) => (attrs.has(name) ? attrs.get(name) : null),
    setAttribute: (name, value) => attrs.set(name, String(value)),
    getAttributeNS: (_ns, name) => (attrs.has(name) ? attrs.get(name) : null),
    setAttributeNS: (_ns, name, value) => attrs.set(name, String(value)),
  };
}

// -- inputs and outputs ----------------------------------------------------------------------
function readRing(spec) {
  const data = typeof spec === "string" ? JSON.parse(readFileSync(spec, "utf8")) : spec;
  const ring = Array.isArray(data) ? (Array.isArray(data[0][0]) ? data[0] : data) : data.contours[0];
  return ring.map(([x, y]) => [+x, -y]); // y-up -> SVG's y-down
}

const pathString = (ring) => "M" + ring.map(([x, y]) => `${x},${y}`).join("L") + "Z";

const NUMBER_OR_COMMAND = /[MLCZmlcz]|[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?/g;

// Vertices of an absolute M/L/C/Z path: M and L points and the end points of C segments.
function pathVertices(d) {
  const tok = d.match(NUMBER_OR_COMMAND) || [];
  const pts = [];
  let cmd = "M";
  for (let i = 0; i < tok.length; ) {
    if (/[A-Za-z]/.test(tok[i])) {
      cmd = tok[i++].toUpperCase();
      if (cmd === "Z") continue;
    }
    if (cmd === "C") {
      pts.push([+tok[i + 4], +tok[i + 5]]);
      i += 6;
    } else {
      pts.push([+tok[i], +tok[i + 1]]);
      i += 2;
    }
  }
  return pts;
}

// Anchors of the first segment of a GSAP raw path (flat [x, y, c1x, c1y, c2x, c2y, x, y, ...]).
function rawPathVertices(rawPath) {
  const seg = rawPath[0];
  const pts = [];
  for (let i = 0; i < seg.length; i += 6) pts.push([seg[i], seg[i + 1]]);
  return pts;
}

// Cubic paths of a closed ring end on their start point: drop that repeat.  Decided once for
// the whole morph from its in-between frames, and applied to the frames with their vertex
// count (not to raw inputs that some libraries return at t = 0 or 1), so that every
// interpolated frame keeps the same vertex count.
function dropClosingRepeat(frames, ts) {
  const inner = frames.filter((_, k) => ts[k] > 0 && ts[k] < 1);
  if (!inner.length) return frames;
  const n = inner[0].length;
  const repeats = n > 1 && inner.every((f) => {
    if (f.length !== n) return false;
    let lo = [Infinity, Infinity], hi = [-Infinity, -Infinity];
    for (const [x, y] of f) {
      lo = [Math.min(lo[0], x), Math.min(lo[1], y)];
      hi = [Math.max(hi[0], x), Math.max(hi[1], y)];
    }
    const diag = Math.hypot(hi[0] - lo[0], hi[1] - lo[1]) || 1;
    return Math.hypot(f[0][0] - f[n - 1][0], f[0][1] - f[n - 1][1]) <= 1e-9 * diag;
  });
  return repeats ? frames.map((f) => (f.length === n ? f.slice(0, -1) : f)) : frames;
}

// -- the peers -------------------------------------------------------------------------------
// Each returns {setup(src, dst) -> state, frame(state, t) -> native output, vertices(native) -> points,
// cubic: whether the output is a cubic path whose last anchor repeats the first}.
const PEERS = {
  flubber: {
    input: (ring) => ring,
    setup: (a, b, opts) => flubber.interpolate(a, b, { string: false, ...opts }),
    frame: (f, t) => f(t),
    vertices: (out) => out.map(([x, y]) => [x, y]),
    cubic: false,
  },
  "d3-interpolate-path": {
    input: pathString,
    setup: (a, b, opts) => interpolatePath(a, b, opts),
    frame: (f, t) => f(t),
    vertices: pathVertices,
    cubic: false,
  },
  polymorph: {
    input: pathString,
    setup: (a, b, opts) => polymorph.interpolate([a, b], opts),
    frame: (f, t) => f(t),
    vertices: pathVertices,
    cubic: true,
  },
  gsap: {
    input: pathString,
    setup: (a, b, opts) => {
      const state = { sink: null };
      state.tween = gsap.to(fakePath(a), {
        morphSVG: {
          shape: b,
          ...opts,
          updateTarget: false,
          render: (rawPath) => state.sink && state.sink(rawPath),
        },
        duration: 1,
        ease: "none",
        paused: true,
      });
      state.tween.render(0, true, true); // the plugin sets up on the first render
      return state;
    },
    frame: (state, t) => {
      state.tween.progress(t);
      return state.raw;
    },
    // The raw path is reused and mutated by every render: copy it when it is rendered.
    capture: (state) => {
      state.sink = (raw) => (state.raw = rawPathVertices(raw));
    },
    vertices: (out) => out,
    dispose: (state) => state.tween.kill(),
    cubic: true,
  },
};

const median = (xs) => {
  const s = [...xs].sort((a, b) => a - b);
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : 0.5 * (s[m - 1] + s[m]);
};

function runJob(job) {
  const peer = PEERS[job.peer];
  if (!peer) throw new Error(`unknown peer ${job.peer}; one of ${Object.keys(PEERS).join(", ")}`);
  const opts = job.options || {};
  const ts = job.ts || Array.from({ length: 101 }, (_, k) => k / 100);
  const repeat = Math.max(1, job.repeat || 1);
  const src = readRing(job.source), dst = readRing(job.target);
  const a = peer.input(src), b = peer.input(dst);

  // Warm-up (with repeat > 1): V8 compiles hot code after it has run a while, and the
  // first library in a process must not pay for that alone (measured: flubber's first job
  // at 5,000 vertices took 3x its steady set-up after two warm-up runs).  At least three
  // untimed runs, more while they take under WARMUP_MS in all (at most twenty).
  // "warmup": a number of untimed runs instead (e.g. 0 for a process already warm).
  const WARMUP_MS = 1500;
  const fixedWarmup = Number.isInteger(job.warmup) ? Math.max(0, job.warmup) : null;
  let warm = 0;
  if (fixedWarmup !== null) {
    for (; warm < fixedWarmup; warm++) {
      const state = peer.setup(a, b, opts);
      for (const t of ts) peer.frame(state, t);
      peer.dispose && peer.dispose(state);
    }
  } else if (repeat > 1) {
    const start = performance.now();
    while (warm < 20 && (warm < 3 || performance.now() - start < WARMUP_MS)) {
      const state = peer.setup(a, b, opts);
      for (const t of ts) peer.frame(state, t);
      peer.dispose && peer.dispose(state);
      warm += 1;
    }
  }
  const setupMs = [], framesMs = [];
  for (let r = 0; r < repeat; r++) {
    const t0 = performance.now();
    const state = peer.setup(a, b, opts);
    const t1 = performance.now();
    const outs = new Array(ts.length);
    for (let k = 0; k < ts.length; k++) outs[k] = peer.frame(state, ts[k]);
    const t2 = performance.now();
    setupMs.push(t1 - t0);
    framesMs.push(t2 - t1);
    peer.dispose && peer.dispose(state);
  }

  const timing = {
    label: job.label ?? null,
    peer: job.peer,
    options: opts,
    setup_ms: median(setupMs),
    frames_ms: median(framesMs),
    setup_runs_ms: setupMs,
    frames_runs_ms: framesMs,
    n_frames: ts.length,
    repeat,
    warmup_runs: warm,
  };
  // "collect": false skips the frames (and their vertex counts): timings only.
  if (job.collect === false) return timing;

  // One more, untimed, to collect the frames as points.
  const state = peer.setup(a, b, opts);
  peer.capture && peer.capture(state);
  let frames = ts.map((t) => peer.vertices(peer.frame(state, t)));
  peer.dispose && peer.dispose(state);
  if (peer.cubic) frames = dropClosingRepeat(frames, ts);
  frames = frames.map((f) => f.map(([x, y]) => [x, -y])); // back to y-up

  const counts = frames.map((f) => f.length);
  const result = {
    ...timing,
    input_vertices: [src.length, dst.length],
    vertices: median(counts),
    vertices_min: Math.min(...counts),
    vertices_max: Math.max(...counts),
  };
  if (job.out) {
    const doc = { frames: ts.map((t, k) => ({ t, contours: [frames[k]] })), ...result };
    writeFileSync(job.out, JSON.stringify(doc));
  }
  return result;
}

function parseArgs(argv) {
  if (argv.length === 1 && !argv[0].startsWith("--")) return JSON.parse(readFileSync(argv[0], "utf8")).jobs;
  const args = {};
  for (let i = 0; i < argv.length; i += 2) {
    if (!argv[i].startsWith("--") || i + 1 >= argv.length) throw new Error(`bad argument ${argv[i]}`);
    args[argv[i].slice(2)] = argv[i + 1];
  }
  const n = +(args.frames || 101);
  return [
    {
      peer: args.peer,
      options: args.options ? JSON.parse(args.options) : {},
      source: args.source,
      target: args.target,
      out: args.out,
      repeat: +(args.repeat || 1),
      ts: Array.from({ length: n }, (_, k) => k / (n - 1)),
    },
  ];
}

function answer(job) {
  try {
    return [JSON.stringify(runJob(job)), true];
  } catch (err) {
    const error = String((err && err.stack) || err).slice(0, 500);
    return [JSON.stringify({ label: job.label ?? null, peer: job.peer, options: job.options || {}, error }), false];
  }
}

if (process.argv[2] === "--serve") {
  // One job per line on stdin, one result line on stdout each, until stdin closes: the
  // benchmarks alternate with shapemorph run by run in a process that stays warm.
  const lines = createInterface({ input: process.stdin, crlfDelay: Infinity });
  for await (const line of lines) {
    if (!line.trim()) continue;
    let job;
    try {
      job = JSON.parse(line);
    } catch (err) {
      console.log(JSON.stringify({ label: null, error: `not a JSON job: ${String(err).slice(0, 200)}` }));
      continue;
    }
    console.log(answer(job)[0]);
  }
} else {
  let failed = 0;
  for (const job of parseArgs(process.argv.slice(2))) {
    const [line, ok] = answer(job);
    if (!ok) failed += 1;
    console.log(line);
  }
  process.exitCode = failed ? 1 : 0;
}
