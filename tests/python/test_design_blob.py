"""The design made on the ground (gss-design --export-design) and loaded by the flight node
(gss-node --design, sil.run --design ground): the blob's layout and CRC against zlib, the node's
cycles identical to an on-board design's, and every bad blob, mismatched flag and rejected
design refused with exit status 2 (bad input) or 1 (rejected) and a message naming --design."""
from __future__ import annotations

import json
import struct
import subprocess
import sys
import zlib

import numpy as np
import pytest
from conftest import ROOT

BIN = ROOT / "build" / "bin"
DESIGN = BIN / "gss-design"
NODE = BIN / "gss-node"


def export(path, *flags):
    return subprocess.run([str(DESIGN), *flags, "--export-design", str(path), "--json"], capture_output=True, text=True,
                          timeout=120)


@pytest.fixture(scope="module")
def blob_path(tmp_path_factory):
    path = tmp_path_factory.mktemp("blob") / "paper.gssd"
    proc = export(path)
    assert proc.returncode == 0, proc.stderr
    return path


def test_the_blob_is_versioned_sized_and_carries_zlibs_crc(blob_path):
    """Header fields where gss_flight.h says, the CRC-32 of everything before it equal to zlib's
    (an independent implementation) and to what gss-design reports."""
    blob = blob_path.read_bytes()
    magic, fmt, version, payload = struct.unpack_from("<4sIII", blob)
    assert magic == b"GSSD" and fmt == 2 and payload == len(blob) - 20
    major, minor, patch = (int(x) for x in subprocess.run([str(DESIGN), "--version"], capture_output=True, text=True,
                                                          timeout=30).stdout.split()[1].split("."))
    assert version == major * 10000 + minor * 100 + patch
    (stored,) = struct.unpack_from("<I", blob, len(blob) - 4)
    assert stored == zlib.crc32(blob[:-4])
    # the configuration's first field, little-endian IEEE 754: the station longitude 45 deg
    assert struct.unpack_from("<d", blob, 16)[0] == 45.0
    info = json.loads(export(blob_path.with_name("again.gssd")).stdout)["design_blob"]
    assert info["bytes"] == len(blob) and int(info["crc32"], 16) == stored
    assert blob_path.with_name("again.gssd").read_bytes() == blob  # the same design, the same bytes


def pipe_input(n=300):
    """Cycles for gss-node --pipe: a decaying deviation about the station at 45 deg E, with a
    stretch of invalid fixes and a late one (steps advance by one period of 60 s)."""
    r_s = 42164.17236 * np.array([np.cos(np.radians(45.0)), np.sin(np.radians(45.0)), 0.0])
    lines = []
    for k in range(n):
        z = np.array([2.0, -1.0, 0.5]) * np.exp(-k / 120.0)
        r = r_s + z
        valid = 0 if 100 <= k < 108 else 1
        fix_t = 60.0 * k - (30.0 if k % 9 == 0 else 0.0)
        x, y, zz = (float(c) for c in r)
        lines.append(f"{k} {60.0 * k!r} {fix_t!r} {x!r} {y!r} {zz!r} 0 0 0 {valid} 0")
    return "\n".join(lines) + "\n"


def test_the_loaded_node_flies_the_on_board_designs_cycles(blob_path):
    """gss-node --pipe prints the design and every cycle's command, bounds and shape with 17
    digits: loading the blob gives the same text as designing at start."""
    text = pipe_input()
    onboard = subprocess.run([str(NODE), "--pipe"], input=text, capture_output=True, text=True, timeout=120)
    loaded = subprocess.run([str(NODE), "--design", str(blob_path), "--pipe"], input=text, capture_output=True,
                            text=True, timeout=120)
    assert onboard.returncode == loaded.returncode == 0, loaded.stderr
    cycles = [ln.split() for ln in onboard.stdout.splitlines()[1:]]
    assert len(cycles) == 300
    modes = {int(c[2]) for c in cycles}  # step status mode degraded bound_valid ...
    assert modes == {0, 1, 2} and sum(int(c[4]) for c in cycles) > 200  # every mode; mostly guaranteed
    assert loaded.stdout == onboard.stdout


def node(*args):
    return subprocess.run([str(NODE), *args, "--pipe"], input="", capture_output=True, text=True, timeout=60)


def test_a_flag_that_differs_from_the_designs_is_refused(blob_path):
    proc = node("--design", str(blob_path), "--period-s", "120")
    assert proc.returncode == 2
    assert "--design: the design was made with --period-s 60, not 120 on this command line" in proc.stderr
    proc = node("--design", str(blob_path), "--method", "paper")
    assert proc.returncode == 2 and "--method normalized, not paper" in proc.stderr


def test_bad_blobs_are_refused_naming_design(blob_path, tmp_path):
    blob = bytearray(blob_path.read_bytes())
    cases = {}
    flipped = bytearray(blob)
    flipped[4000] ^= 0x10
    cases["flipped"] = bytes(flipped)
    cases["short"] = bytes(blob[:100])
    cases["long"] = bytes(blob) + b"\0"
    resealed = bytearray(blob)
    struct.pack_into("<I", resealed, 8, 99999)  # another library version, CRC recomputed
    struct.pack_into("<I", resealed, len(resealed) - 4, zlib.crc32(bytes(resealed[:-4])))
    cases["other_version"] = bytes(resealed)
    for name, data in cases.items():
        path = tmp_path / f"{name}.gssd"
        path.write_bytes(data)
        proc = node("--design", str(path))
        assert proc.returncode == 2, (name, proc.stderr)
        assert "--design" in proc.stderr and "Traceback" not in proc.stderr, (name, proc.stderr)
    assert "is 100 bytes, a design blob is" in node("--design", str(tmp_path / "short.gssd")).stderr
    assert "(status bad_design)" in node("--design", str(tmp_path / "flipped.gssd")).stderr
    proc = node("--design", str(tmp_path / "missing.gssd"))
    assert proc.returncode == 2 and "cannot open" in proc.stderr


def test_gss_design_exports_only_a_design_it_accepts(tmp_path):
    path = tmp_path / "far.gssd"
    proc = export(path, "--q-kmps2", "1e-4")  # the bound leaves the validity region
    assert proc.returncode == 1 and not path.exists()
    assert "--export-design: not written: the design is rejected (outside_validity_region)" in proc.stderr
    assert json.loads(proc.stdout)["status"] == "outside_validity_region"
    proc = export(tmp_path / "no" / "such" / "dir.gssd")
    assert proc.returncode == 2 and "--export-design: cannot write" in proc.stderr
    assert json.loads(proc.stdout)["status"] == "export_failed"


def run(tmp_path, name, *args):
    out = tmp_path / name
    proc = subprocess.run([sys.executable, "-m", "sil.run", "--quiet", "--out", str(out), *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=600)
    return proc, out


def test_a_sil_run_on_the_ground_design_is_the_on_board_ones(tmp_path):
    """sil.run --design ground: gss-design exports the blob into the run's folder, the node loads
    it; the trajectory is byte for byte the on-board design's; summary and report say which."""
    common = ["--scenario", "sil/scenarios/paper.toml", "--duration-days", "0.25"]
    p1, onboard = run(tmp_path, "onboard", *common)
    p2, ground = run(tmp_path, "ground", *common, "--design", "ground")
    assert p1.returncode == p2.returncode == 0, p2.stderr
    assert (ground / "trajectory.csv").read_bytes() == (onboard / "trajectory.csv").read_bytes()
    s = json.loads((ground / "summary.json").read_text())
    blob = (ground / "design.gssd").read_bytes()
    assert s["design"]["made"] == "ground" and int(s["design"]["crc32"], 16) == zlib.crc32(blob[:-4])
    assert json.loads((onboard / "summary.json").read_text())["design"] == {"made": "onboard"}
    assert "Design made on the ground" in (ground / "report.md").read_text()
    assert "Design made on board" in (onboard / "report.md").read_text()


def test_a_ground_design_gss_design_rejects_stops_the_run_before_it_starts(tmp_path):
    scenario = tmp_path / "far.toml"
    text = (ROOT / "sil" / "scenarios" / "paper.toml").read_text().replace("q_kmps2 = 2e-8", "q_kmps2 = 1e-4")
    assert "q_kmps2 = 1e-4" in text
    scenario.write_text(text)
    proc, out = run(tmp_path, "far", "--scenario", str(scenario), "--design", "ground")
    assert proc.returncode == 2 and not out.exists()
    assert "the ground design (gss-design --export-design) refuses the scenario" in proc.stderr
    assert "Traceback" not in proc.stderr
