"""Seed 000's linear GEO model and the exact worst case of the sampled loop, in numpy/scipy.

Written from the equations (docs/design.md 2, 2.1), independently of the C flight code, so that
the tests and the report can check the C results against it.
"""
from __future__ import annotations

import json
import math
import subprocess
from pathlib import Path

import numpy as np
import scipy.integrate
import scipy.linalg

ROOT = Path(__file__).resolve().parents[1]
GSS_DESIGN = ROOT / "build" / "bin" / "gss-design"

MU_KM3PS2 = 398600.4418  # EGM96 / IERS 2010
RATE_RADPS = 7.292115e-5  # IERS 2010
R_S_KM = (MU_KM3PS2 / RATE_RADPS**2) ** (1.0 / 3.0)
OUTPUT_NAMES = ["x", "y", "z", "vx", "vy", "vz", "longitude", "latitude", "radius"]
OUTPUT_UNITS = ["km", "km", "km", "km/s", "km/s", "km/s", "deg", "deg", "km"]


def run_design(*args: str) -> dict:
    """gss-design --json with the given flags, parsed."""
    if not GSS_DESIGN.exists():
        raise FileNotFoundError(f"{GSS_DESIGN} is missing: run `make` first")
    proc = subprocess.run([str(GSS_DESIGN), "--json", *args], capture_output=True, text=True, timeout=600)
    if proc.returncode != 0:
        raise RuntimeError(f"gss-design failed ({proc.returncode}): {proc.stderr.strip()}")
    return json.loads(proc.stdout)


def geo_model(lambda_deg: float):
    """A~, A_ and A of seed 000 eq. (7)."""
    lam = math.radians(lambda_deg)
    rs = R_S_KM * np.array([math.cos(lam), math.sin(lam), 0.0])
    a_tilde = 3.0 * MU_KM3PS2 / R_S_KM**5 * (np.outer(rs, rs) - R_S_KM**2 / 3.0 * np.diag([0.0, 0.0, 1.0]))
    a_under = 2.0 * RATE_RADPS * np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    a = np.zeros((6, 6))
    a[:3, 3:] = np.eye(3)
    a[3:, :3] = a_tilde
    a[3:, 3:] = a_under
    return a_tilde, a_under, a


def gain_eq22(lambda_deg: float, s, tau: float, alpha: float) -> np.ndarray:
    """K(alpha) of eq. (22): U = K Z."""
    a_tilde, a_under, _ = geo_model(lambda_deg)
    smat = np.diag(s)
    return -np.hstack([alpha * a_tilde + smat / (2 * tau), alpha * a_under + smat + np.eye(3) / (2 * tau)])


def sampled_loop(lambda_deg: float, s, tau: float, alpha: float, period_s: float):
    """(A, Phi) with Phi = e^{AT} + (int_0^T e^{As} ds) B K (zero-order hold)."""
    _, _, a = geo_model(lambda_deg)
    k = gain_eq22(lambda_deg, s, tau, alpha)
    gamma, _ = scipy.integrate.quad_vec(lambda t: scipy.linalg.expm(a * t), 0.0, period_s, epsrel=1e-14)
    return a, scipy.linalg.expm(a * period_s) + gamma[:, 3:] @ k


def output_directions(lambda_deg: float) -> np.ndarray:
    """Rows: x, y, z, vx, vy, vz, longitude (deg), latitude (deg), radius (km) directions."""
    lam = math.radians(lambda_deg)
    l = np.zeros((9, 6))
    l[:6, :6] = np.eye(6)
    l[6, :2] = np.array([-math.sin(lam), math.cos(lam)]) * math.degrees(1.0) / R_S_KM
    l[7, 2] = math.degrees(1.0) / R_S_KM
    l[8, :2] = [math.cos(lam), math.sin(lam)]
    return l


def exact_support(a: np.ndarray, phi: np.ndarray, period_s: float, q: float, ls: np.ndarray) -> np.ndarray:
    """Exact worst case along each row of ls: h(l) = sum_k q int_0^T |B^T e^{A^T s} (Phi^T)^k l| ds,
    by scipy's adaptive quad_vec over all terms at once."""
    rho = max(abs(np.linalg.eigvals(phi)))
    # Terms decay like k rho^k (defective pairs). After 36 / -ln(rho) terms the next one is
    # below k e^-36 ~ 5e-12 of the first, i.e. < 1e-14 of the sum (~1/(1 - rho) first terms).
    n_terms = int(math.ceil(36.0 / -math.log(rho)))
    ls = np.atleast_2d(ls)
    m = np.empty((n_terms, ls.shape[0], 6))
    m[0] = ls
    for i in range(1, n_terms):
        m[i] = m[i - 1] @ phi  # rows: (Phi^T m)^T = m^T Phi
    flat = m.reshape(-1, 6).T

    def integrand(s):
        u = scipy.linalg.expm(a * s)[:, 3:].T @ flat  # (e^{As} B)^T m
        return np.sqrt(np.sum(u * u, axis=0))

    val, _ = scipy.integrate.quad_vec(integrand, 0.0, period_s, epsrel=1e-12, epsabs=0.0, norm="max", limit=2000)
    return q * val.reshape(n_terms, ls.shape[0]).sum(axis=0)
