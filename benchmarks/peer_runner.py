"""Run the JavaScript peers (``peers/run_peer.mjs``) from the benchmark scripts.

The peers are installed with ``npm ci`` in ``benchmarks/peers/`` (pinned by its
``package-lock.json``).  :func:`run_jobs` writes one batch of jobs to a
temporary JSON file, runs Node once on it and returns one result per job,
with ``"error"`` set where the library failed.  :class:`PeerServer` keeps one
Node process running and answers one job at a time, so that a benchmark can
alternate shapemorph and the peers run by run.

:data:`PEER_CONFIGS` lists each library at its defaults plus the settings that
make the comparison fair where the defaults are not:

- flubber's ``maxSegmentLength`` is absolute (10 units, tuned for a few hundred
  pixels): the fair setting is 2% of the larger input's bounding-box side,
  which is the default on a 500-unit canvas;
- polymorph rounds its output to integers (``precision: 0``): the fair setting
  is ``precision: 6``.

GSAP is read from its raw path (full precision), so its string rounding does
not enter; d3-interpolate-path has no setting that bears on the geometry.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

PEERS_DIR = Path(__file__).resolve().parent / "peers"

__all__ = ["PEERS_DIR", "PEER_CONFIGS", "PeerConfig", "PeerServer", "peers_available", "run_jobs"]


def _no_options(P: np.ndarray, Q: np.ndarray) -> dict:
    return {}


def _flubber_relative(P: np.ndarray, Q: np.ndarray) -> dict:
    side = max(float(np.ptp(P, axis=0).max()), float(np.ptp(Q, axis=0).max()))
    return {"maxSegmentLength": 0.02 * side}


@dataclass(frozen=True)
class PeerConfig:
    """One library with one group of settings.

    Attributes
    ----------
    name : str
        Label in the tables.
    peer : str
        Library key understood by ``run_peer.mjs``.
    options : callable
        ``options(P, Q) -> dict`` of library options for a pair (some are
        relative to the pair's size).
    note : str
        What the settings are.
    """

    name: str
    peer: str
    options: Callable[[np.ndarray, np.ndarray], dict] = field(default=_no_options)
    note: str = "defaults"


PEER_CONFIGS: tuple[PeerConfig, ...] = (
    PeerConfig("flubber", "flubber", note="defaults (maxSegmentLength 10 units)"),
    PeerConfig("flubber (rel. segments)", "flubber", _flubber_relative, "maxSegmentLength = 2% of the larger bbox side"),
    PeerConfig("GSAP MorphSVG", "gsap", note="defaults (linear, shapeIndex auto, map size)"),
    PeerConfig("polymorph", "polymorph", note="defaults (rounds to integers)"),
    PeerConfig("polymorph (precision 6)", "polymorph", lambda P, Q: {"precision": 6}, "precision 6"),
    PeerConfig("d3-interpolate-path", "d3-interpolate-path"),
)


def peers_available(peers_dir: Path = PEERS_DIR) -> str | None:
    """``None`` if the peers can run, else the reason they cannot."""
    if shutil.which("node") is None:
        return "node is not on PATH"
    if not (peers_dir / "node_modules").is_dir():
        return f"no {peers_dir / 'node_modules'} (run `npm ci` in {peers_dir})"
    return None


def run_jobs(jobs: list[dict], peers_dir: Path = PEERS_DIR, timeout_s: float = 3600) -> list[dict]:
    """Run jobs in one Node process.

    Parameters
    ----------
    jobs : list of dict
        Each with ``peer``, ``options``, ``source`` and ``target`` (point lists
        or JSON paths), ``ts``, and optionally ``repeat``, ``out`` and ``label``.

    Returns
    -------
    list of dict
        One per job, in order: the timings and vertex counts, or ``"error"``.
    """
    if not jobs:
        return []
    with tempfile.TemporaryDirectory(prefix="shapemorph-peers-") as td:
        path = Path(td) / "jobs.json"
        path.write_text(json.dumps({"jobs": jobs}))
        proc = subprocess.run(
            ["node", str(peers_dir / "run_peer.mjs"), str(path)],
            cwd=peers_dir,
            capture_output=True,
            text=True,
            timeout=timeout_s,
        )
    results = [json.loads(line) for line in proc.stdout.splitlines() if line.startswith("{")]
    if len(results) != len(jobs):
        raise RuntimeError(f"run_peer.mjs returned {len(results)} results for {len(jobs)} jobs: {proc.stderr[-2000:]}")
    return results


class PeerServer:
    """One Node process (``run_peer.mjs --serve``) answering jobs one at a time.

    Use as a context manager; :meth:`run` sends a job (as for
    :func:`run_jobs`) and returns its result.  The process stays warm
    between jobs, so a job may ask for ``"warmup": 0``.
    """

    def __init__(self, peers_dir: Path = PEERS_DIR) -> None:
        self._stderr = tempfile.TemporaryFile(mode="w+")  # a pipe nobody reads could fill up
        self._proc = subprocess.Popen(
            ["node", str(peers_dir / "run_peer.mjs"), "--serve"],
            cwd=peers_dir,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=self._stderr,
            text=True,
            bufsize=1,
        )

    def run(self, job: dict, fields: str | None = None) -> dict:
        """The result of one job; RuntimeError if the process has gone.

        ``fields``: more members of the job, already as JSON text (``'"source": [...]'``),
        so that large inputs are serialised once rather than held as Python lists.
        """
        proc = self._proc
        line = json.dumps(job)
        if fields:
            line = f"{line[:-1]}, {fields}}}" if job else f"{{{fields}}}"
        try:
            proc.stdin.write(line + "\n")
            proc.stdin.flush()
            line = proc.stdout.readline()
        except (BrokenPipeError, OSError) as exc:
            raise RuntimeError(f"run_peer.mjs --serve stopped: {exc}") from None
        if not line:
            self._stderr.seek(0)
            raise RuntimeError(f"run_peer.mjs --serve stopped: {self._stderr.read()[-2000:]}")
        return json.loads(line)

    def close(self) -> None:
        """Close stdin and wait for the process to end."""
        if self._proc.poll() is None:
            self._proc.stdin.close()
            try:
                self._proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait()
        self._proc.stdout.close()
        self._stderr.close()

    def __enter__(self) -> "PeerServer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
