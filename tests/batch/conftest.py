"""Batch tests: manifests of real pairs from the shipped benchmark data, and the outputs the API makes of them."""

from __future__ import annotations

import csv
import json
import os
import signal
import threading
import time
from pathlib import Path

import pytest

import shapemorph
from shapemorph.batch import STATE_DIR

REAL = Path(__file__).resolve().parents[2] / "benchmarks" / "data" / "real"
# Single-contour pairs that morph in a few hundredths of a second.
FAST = ["glyph_L_dejavusans__glyph_one_dejavusans", "icon_star_mdi__icon_star_ph",
        "state_california__state_colorado", "icon_airplane_mdi__icon_airplane_ph",
        "state_utah__state_west_virginia", "state_oklahoma__state_tennessee"]
# A pair of two contours each (a hole), about 0.2 s.
SEVERAL = "glyph_o_lower_dejavusans__glyph_a_lower_dejavusans"
# Pairs of 400-600 frame vertices: 120 frames of them take about half a second to write (JSON),
# time to kill a worker mid-job.
SLOW = ["glyph_S_dejavusans__glyph_two_dejavusans", "icon_bone_mdi__icon_bone_ph", "state_maine__state_maryland"]


def pair(name: str) -> tuple[Path, Path]:
    return REAL / name / "source.json", REAL / name / "target.json"


def write_csv(path: Path, rows: list[dict]) -> Path:
    names = list(dict.fromkeys(k for row in rows for k in row))
    with open(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, names)
        writer.writeheader()
        writer.writerows(rows)
    return path


def write_jsonl(path: Path, rows: list[dict]) -> Path:
    path.write_text("".join(json.dumps(row) + "\n" for row in rows), encoding="utf-8")
    return path


def rows(names=FAST, **options) -> list[dict]:
    """One job per pair, written as NAME.json, with these options."""
    out = []
    for name in names:
        src, tgt = pair(name)
        out.append({"source": str(src), "target": str(tgt), "output": f"{name}.json", **options})
    return out


def reference(tmp_path: Path, name: str, output: str, morph=None, **save) -> bytes:
    """What calling the public API directly writes for the pair ``name``."""
    src, tgt = pair(name)
    path = tmp_path / "reference" / output
    path.parent.mkdir(parents=True, exist_ok=True)
    folder = output.endswith("/")
    m = shapemorph.morph(shapemorph.read(src), shapemorph.read(tgt), **(morph or {}))
    m.save(f"{path}/" if folder else path, **save)
    return b"" if folder else path.read_bytes()


def debris(outdir: Path) -> list[str]:
    """Half-written files (``*.part``) and start markers of jobs left anywhere under ``outdir``."""
    parts = [str(p) for p in outdir.rglob("*.part")]
    running = outdir / STATE_DIR / "running"
    return parts + ([str(p) for p in running.iterdir()] if running.is_dir() else [])


class Killer(threading.Thread):
    """Kills (SIGKILL) the first process seen running a job of ``outdir``, ``delay`` seconds after it started.

    Each job's start marker holds the process id of the worker running it.
    Use it as a context manager around the batch: it stops looking when the
    batch is over.
    """

    def __init__(self, outdir: Path, delay: float = 0.3) -> None:
        super().__init__(daemon=True)
        self.running = Path(outdir) / STATE_DIR / "running"
        self.delay = delay
        self.killed: tuple[int, str] | None = None
        self._over = threading.Event()

    def __enter__(self) -> "Killer":
        self.start()
        return self

    def __exit__(self, *exc) -> None:
        self._over.set()
        self.join()

    def run(self) -> None:
        while not self._over.is_set():
            for marker in self.running.glob("*") if self.running.is_dir() else ():
                try:
                    pid, output = marker.read_text().split(maxsplit=1)
                except (OSError, ValueError):
                    continue
                time.sleep(self.delay)
                if not marker.exists():
                    continue
                os.kill(int(pid), signal.SIGKILL)
                self.killed = (int(pid), output.strip())
                return
            time.sleep(0.01)


@pytest.fixture
def killer():
    return Killer
