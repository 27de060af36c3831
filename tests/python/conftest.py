"""Shared fixtures for the Python tests. `make test` builds everything before pytest runs."""
from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
GSS_DESIGN = ROOT / "build" / "bin" / "gss-design"

MU = 398600.4418  # km^3/s^2 (EGM96 / IERS 2010)
RATE = 7.292115e-5  # rad/s (IERS 2010)


def run_design(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    if not GSS_DESIGN.exists():
        pytest.fail(f"{GSS_DESIGN} missing: run `make` first")
    proc = subprocess.run([str(GSS_DESIGN), *args], capture_output=True, text=True, timeout=60)
    if check and proc.returncode != 0:
        raise AssertionError(f"gss-design {args} exited {proc.returncode}: {proc.stderr}")
    return proc


def design_json(*args: str) -> dict:
    return json.loads(run_design("--json", *args).stdout)


def geo_model(lambda_deg: float):
    """A~, A_ and A of seed 000 eq. (7), written out from the paper (independent of fsw/)."""
    r_s = (MU / RATE**2) ** (1.0 / 3.0)
    lam = np.radians(lambda_deg)
    rs = r_s * np.array([np.cos(lam), np.sin(lam), 0.0])
    a_tilde = 3.0 * MU / r_s**5 * (np.outer(rs, rs) - r_s**2 / 3.0 * np.diag([0.0, 0.0, 1.0]))
    a_under = 2.0 * RATE * np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    a = np.zeros((6, 6))
    a[:3, 3:] = np.eye(3)
    a[3:, :3] = a_tilde
    a[3:, 3:] = a_under
    return a_tilde, a_under, a


def gain_eq22(lambda_deg, s, tau, alpha):
    a_tilde, a_under, _ = geo_model(lambda_deg)
    smat = np.diag(s)
    return -np.hstack([alpha * a_tilde + smat / (2 * tau), alpha * a_under + smat + np.eye(3) / (2 * tau)])
