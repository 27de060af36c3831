"""Shared fixtures for the Python tests. `make test` builds everything before pytest runs."""
from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest

from gsscommon.model import GSS_DESIGN, gain_eq22, geo_model  # noqa: F401  (re-exported)

ROOT = Path(__file__).resolve().parents[2]


def run_design(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    if not GSS_DESIGN.exists():
        pytest.fail(f"{GSS_DESIGN} missing: run `make` first")
    proc = subprocess.run([str(GSS_DESIGN), *args], capture_output=True, text=True, timeout=120)
    if check and proc.returncode != 0:
        raise AssertionError(f"gss-design {args} exited {proc.returncode}: {proc.stderr}")
    return proc


def design_json(*args: str) -> dict:
    return json.loads(run_design("--json", *args).stdout)


# A box-law scenario's [forces]: the onboard model's content (EGM96 4x4, the Sun, the Moon, SRP), which
# sil/scenario.py requires under the box law (a plant without one of them is a [truth] entry).
BOX_FORCES = "[forces]\ngravity_degree = 4\ngravity_order = 4\nsun = true\nmoon = true\nsrp = true\n"
