"""Bounds from gss-design against an independent scipy computation of the exact worst case
of the sampled-data loop (support function of its limit set), and their tightness."""
from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg

from conftest import design_json, gain_eq22, geo_model, run_design

REQUIRED = ["discrete_paper", "discrete_default", "discrete_tight", "continuous_eq28",
            "lyapunov_paper", "lyapunov_improved"]
FIELDS = ["position_km", "velocity_kmps", "longitude_deg", "latitude_deg", "radius_km"]
S_PAPER = [5e-4, 2e-4, 1.5e-4]
TAU = 2500.0


def outputs(block: dict) -> np.ndarray:
    return np.array(block["position_km"] + block["velocity_kmps"] +
                    [block["longitude_deg"], block["latitude_deg"], block["radius_km"]])


def directions(lambda_deg: float) -> np.ndarray:
    r_s = (398600.4418 / 7.292115e-5**2) ** (1.0 / 3.0)
    lam = math.radians(lambda_deg)
    l = np.zeros((9, 6))
    l[:6, :6] = np.eye(6)
    l[6, :2] = np.array([-math.sin(lam), math.cos(lam)]) * math.degrees(1.0) / r_s
    l[7, 2] = math.degrees(1.0) / r_s
    l[8, :2] = [math.cos(lam), math.sin(lam)]
    return l


def exact_support_scipy(alpha: float, period: float, q: float, lambda_deg: float = 45.0) -> np.ndarray:
    """h(l) = sum_k q int_0^T |B^T e^{A^T s} (Phi^T)^k l| ds, written from DESIGN.md 2.1 with
    scipy's expm and adaptive quad_vec (independent of the C code and of its quadrature)."""
    _, _, a = geo_model(lambda_deg)
    k = gain_eq22(lambda_deg, S_PAPER, TAU, alpha)
    gamma, _ = scipy.integrate.quad_vec(lambda s: scipy.linalg.expm(a * s), 0.0, period, epsrel=1e-14)
    phi = scipy.linalg.expm(a * period) + gamma[:, 3:] @ k
    rho = max(abs(np.linalg.eigvals(phi)))
    # Terms decay like k rho^k (the defective pair). After 36 / -ln(rho) terms the next one is
    # below k e^-36 ~ 5e-12 of the first, i.e. < 1e-14 of the sum (~1/(1 - rho) first terms).
    n_terms = int(math.ceil(36.0 / -math.log(rho)))
    ls = directions(lambda_deg)
    m = np.empty((n_terms, 9, 6))
    m[0] = ls
    for i in range(1, n_terms):
        m[i] = m[i - 1] @ phi  # rows: (Phi^T m)^T = m^T Phi
    flat = m.reshape(-1, 6).T  # 6 x (n_terms * 9)

    def integrand(s):
        u = scipy.linalg.expm(a * s)[:, 3:].T @ flat  # B^T e^{A^T s} m = (e^{As} B)^T m
        return np.sqrt(np.sum(u * u, axis=0))

    val, _err = scipy.integrate.quad_vec(integrand, 0.0, period, epsrel=1e-12, epsabs=0.0,
                                         norm="max", limit=2000)
    return q * val.reshape(n_terms, 9).sum(axis=0)


CASES = [(a, t) for a in (0.8, 1.0, 1.2) for t in (10.0, 60.0, 600.0)]


@pytest.fixture(scope="module")
def designs():
    cache = {}
    for alpha, period in CASES:
        cache[(alpha, period)] = design_json("--alpha", str(alpha), "--period-s", str(period))
    return cache


def test_bounds_json_has_every_method(designs):
    b = designs[(1.0, 60.0)]["bounds"]
    assert b["q_kmps2"] == 2e-8
    assert b["onboard_method"] == "normalized"
    for name in REQUIRED:
        for field in FIELDS:
            assert field in b["methods"][name], (name, field)
    assert len(b["exact"]["position_km"]) == 3 and len(b["exact"]["velocity_kmps"]) == 3
    assert b["exact_rel_accuracy"] < 1e-8
    assert b["tail_eps_max"] < 1e-10


@pytest.mark.parametrize("alpha,period", CASES)
def test_every_bound_is_sound_against_scipy_exact(designs, alpha, period):
    d = designs[(alpha, period)]
    b = d["bounds"]
    exact = exact_support_scipy(alpha, period, b["q_kmps2"])
    mine = outputs(b["exact"])
    # Two independent quadratures of the same sum: the C composite rule reports its own
    # estimate (<= 1e-9); quad_vec was asked for 1e-12. Agreement to 1e-8 relative.
    np.testing.assert_allclose(mine, exact, rtol=1e-8)
    for name, block in b["methods"].items():
        ratio = outputs(block) / exact
        assert np.all(ratio >= 1.0 - 1e-9), (name, ratio)
    # The direction-tight family is exact up to Cauchy-Schwarz within each period, a gap that
    # grows with T times the loop rates: measured <= 1.0002 at T <= 60 s, <= 1.0094 at 600 s.
    tight = outputs(b["methods"]["discrete_tight"]) / exact
    assert np.all(tight <= (1.001 if period <= 60.0 else 1.02)), tight


@pytest.mark.parametrize("period", [10.0, 60.0])
def test_tightness_targets(designs, period):
    b = designs[(1.0, period)]["bounds"]
    exact = outputs(b["exact"])
    default = outputs(b["methods"]["discrete_default"]) / exact
    tight = outputs(b["methods"]["discrete_tight"]) / exact
    pos_geo = [0, 1, 2, 6, 7, 8]
    assert np.all(default[pos_geo] <= 1.10), default
    assert np.all(tight[6:] <= 1.01), tight
    # The paper's own choices are orders of magnitude looser (recorded in the README).
    assert np.all(outputs(b["methods"]["discrete_paper"])[pos_geo] / exact[pos_geo] > 20)
    assert np.all(outputs(b["methods"]["lyapunov_paper"])[pos_geo] / exact[pos_geo] > 1e6)


def test_method_flag_selects_the_onboard_rule():
    d = design_json("--method", "scaled_trace")
    b = d["bounds"]
    assert b["onboard_method"] == "scaled_trace"
    assert b["methods"]["discrete_default"]["position_km"] == b["methods"]["discrete_scaled_trace"]["position_km"]
    proc = run_design("--method", "best", check=False)
    assert proc.returncode == 2 and "--method" in proc.stderr
    proc = run_design("--q-kmps2", "0", check=False)
    assert proc.returncode == 2 and "--q-kmps2" in proc.stderr
