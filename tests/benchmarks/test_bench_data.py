"""The benchmark sets shipped in ``benchmarks/data``: complete, unchanged, and each outline's origin stated."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest

DATA = Path(__file__).resolve().parents[2] / "benchmarks" / "data"
SETS = {"pairs": 66, "real": 97, "artic": 121}  # files per set: 22 x 3; 32 x 3 + rotated.json; 40 x 3 + index.json
PACKAGES = {  # the five packages of data/README.md, by the outline name's ending
    "_mdi": ("@mdi/svg (npm)", "Apache-2.0 (Pictogrammers)"),
    "_tabler": ("@tabler/icons (npm)", "MIT"),
    "_ph": ("@iconify-json/ph (npm)", "MIT (Phosphor Icons)"),
    "_dejavusans": ("matplotlib (PyPI) bundled DejaVu Sans", "Bitstream Vera / DejaVu license (permissive)"),
    "state_": ("us-atlas (npm) states-albers-10m.json",
               "ISC (package); US Census Bureau cartographic boundaries, public domain"),
}


def _package(name: str) -> str:
    if name.startswith("state_"):
        return "state_"
    found = [k for k in PACKAGES if k != "state_" and (name.endswith(k) or f"{k}_" in name)]
    assert len(found) == 1, name
    return found[0]


def _listed() -> dict[str, str]:
    rows = (line.split(maxsplit=1) for line in (DATA / "SHA256SUMS").read_text().splitlines())
    return {path.strip(): digest for digest, path in rows}


def test_every_file_is_listed_with_its_checksum():
    listed = _listed()
    present = {str(p.relative_to(DATA)) for s in SETS for p in (DATA / s).rglob("*") if p.is_file()}
    assert present == set(listed)
    for s, n in SETS.items():
        assert sum(k.startswith(f"{s}/") for k in listed) == n
    for rel, digest in listed.items():
        assert hashlib.sha256((DATA / rel).read_bytes()).hexdigest() == digest, rel


def test_real_outlines_name_their_package_and_licence():
    files = sorted((DATA / "real").glob("*/*.json"))
    assert len(files) == 64
    for f in files:
        doc = json.loads(f.read_text())
        assert (doc["source_package"], doc["license"]) == PACKAGES[_package(doc["name"])], f
    rotated = json.loads((DATA / "real" / "rotated.json").read_text())
    assert set(rotated) <= {p.name for p in (DATA / "real").iterdir() if p.is_dir()}


@pytest.mark.parametrize("where", ["pairs", "artic"])
def test_derived_outlines_name_their_original(where):
    folders = sorted(p for p in (DATA / where).iterdir() if p.is_dir())
    assert len(folders) == {"pairs": 22, "artic": 40}[where]
    for d in folders:
        if where == "pairs":
            name = json.loads((d / "source.json").read_text())["from"]
            assert json.loads((d / "target.json").read_text())["from"].startswith(name)
        else:
            name = json.loads((d / "truth.json").read_text())["params"]["shape"]
            assert d.name.endswith(name)
        _package(name)
    if where == "artic":
        assert sorted(json.loads((DATA / "artic" / "index.json").read_text())) == [d.name for d in folders]


def test_licence_texts_are_shipped():
    readme = (DATA / "README.md").read_text()
    for f in ("Apache-2.0.txt", "mdi-svg-LICENSE.txt", "tabler-icons-LICENSE.txt", "phosphor-LICENSE.txt",
              "dejavu-LICENSE.txt", "us-atlas-LICENSE.txt"):
        assert (DATA / "licenses" / f).stat().st_size > 300 and f"licenses/{f}" in readme
