"""Bounds from gss-design against an independent scipy computation of the exact worst case
of the sampled-data loop (support function of its limit set), and their tightness."""
from __future__ import annotations

import numpy as np
import pytest
from conftest import design_json, run_design

from gsscommon.model import exact_support, output_directions, sampled_loop

REQUIRED = ["discrete_paper", "discrete_default", "discrete_tight", "continuous_eq28",
            "lyapunov_paper", "lyapunov_improved"]
FIELDS = ["position_km", "velocity_kmps", "longitude_deg", "latitude_deg", "radius_km"]
S_PAPER = [5e-4, 2e-4, 1.5e-4]
TAU = 2500.0


def outputs(block: dict) -> np.ndarray:
    return np.array(block["position_km"] + block["velocity_kmps"] +
                    [block["longitude_deg"], block["latitude_deg"], block["radius_km"]])


def exact_support_scipy(alpha: float, period: float, q: float, lambda_deg: float = 45.0) -> np.ndarray:
    a, phi = sampled_loop(lambda_deg, S_PAPER, TAU, alpha, period)
    return exact_support(a, phi, period, q, output_directions(lambda_deg))


CASES = [(a, t) for a in (0.8, 1.0, 1.2) for t in (10.0, 60.0, 600.0)]


@pytest.fixture(scope="module")
def designs():
    cache = {}
    for alpha, period in CASES:
        cache[(alpha, period)] = design_json("--alpha", str(alpha), "--period-s", str(period))
    return cache


def test_bounds_json_has_every_method(designs):
    d = designs[(1.0, 60.0)]
    b = d["bounds"]
    # Every method is computed at the q the flight's bound covers: q_eff = q + its terms.
    assert d["config"]["q_kmps2"] == 2e-8
    assert b["q_eff_kmps2"] == d["disturbance"]["q_eff_kmps2"] > 2e-8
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
    exact = exact_support_scipy(alpha, period, b["q_eff_kmps2"])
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
    # The paper's own choices are orders of magnitude looser (recorded in docs/bounds.md).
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
