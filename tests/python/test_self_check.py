"""The guarantee watches itself (gss_flight.h, "Self-check"; docs/guarantee.md, "The claim and its
monitoring"): every fix tested against the set the flight claims, with truths that differ from
what the flight software is told.

* The gauge of a fix in the predicted set grown by its error set (gss_ellipsoid_sum_gauge) against
  an independent maximization over the Minkowski-sum family (scipy).
* The real flight step (gss-node --pipe) against the independent plant of tools/flight_audit.py,
  the paper's law, with exact fixes and with navigation errors at their bound, for each kind of
  mismatch, away from the paper's configuration (stations, alpha, T from 10 to 600 s, with and
  without missed cycles and invalid fixes): no cycle reported as guaranteed may have the truth
  outside its claim; the strong mismatches must be noticed (inconsistent fixes).
* The SIL (plant, LCM, node) with the box law: a leak and a thrust error, exact fixes: 0 steps
  outside a guaranteed set; and a navigation bias beyond the told bound, which no fix can reveal:
  the run is not certified (exit 1).
"""
from __future__ import annotations

import ctypes
import json
import subprocess
import sys

import numpy as np
import pytest
import scipy.optimize
from conftest import ROOT

from tools.flight_audit import Case, audit

LIB = ROOT / "build" / "lib" / "libgssfsw.so"
TOL = 1e-9  # the claim's level is solved in double precision on shapes conditioned ~1e6


def _gauge_c(h, n, d, w):
    lib = ctypes.CDLL(str(LIB))
    mat = ctypes.c_double * 36
    vec = ctypes.c_double * 6
    up, lo = ctypes.c_double(), ctypes.c_double()
    st = lib.gss_ellipsoid_sum_gauge(mat(*h.ravel()), mat(*n.ravel()), vec(*d), vec(*w), ctypes.byref(up),
                                     ctypes.byref(lo))
    assert st == 0
    return up.value, lo.value


def _gauge_exact(h, n, d):
    """max over beta of d^T ((1 + beta) H + (1 + 1/beta) N)^-1 d (= the squared gauge: the sum is the
    intersection of that family), on a grid of ln(beta) then refined by a bounded scalar search."""
    def neg(t):
        return -float(d @ np.linalg.solve((1 + np.exp(t)) * h + (1 + np.exp(-t)) * n, d))
    grid = np.linspace(-50, 50, 2001)
    t0 = grid[int(np.argmin([neg(t) for t in grid]))]
    r = scipy.optimize.minimize_scalar(neg, bounds=(t0 - 0.06, t0 + 0.06), method="bounded",
                                       options={"xatol": 1e-12})
    return np.sqrt(-r.fun)


def test_gauge_against_an_independent_maximization():
    """Random sets shaped as the flight's (positions ~km, velocities ~1e-4 km/s, navigation sets from
    1 m to 100 km and 1e-9 to 1e-5 km/s), each fix scaled to exact gauges 0.3, 0.97, 1.05 and 3:
    lower <= exact <= upper always, and the two within 1e-3 whenever the upper bound is above 0.9
    (below, one solve's bound is returned as it is: the fix is inside either way)."""
    rng = np.random.default_rng(5)
    scale = np.array([1, 1, 1, 1e-4, 1e-4, 1e-4])
    worst = 0.0
    searched = 0
    for _ in range(30):
        a = rng.normal(size=(6, 6))
        h = a @ a.T * np.outer(scale, scale) * 10 ** rng.uniform(-3, 1) + 1e-6 * np.diag(scale ** 2)
        n = np.diag(np.r_[[2 * (10 ** rng.uniform(-6, -1)) ** 2] * 3, [2 * (10 ** rng.uniform(-9, -5)) ** 2] * 3])
        d0 = rng.normal(size=6) * scale
        ex0 = _gauge_exact(h, n, d0)  # the gauge is homogeneous: g(t d) = t g(d)
        for target in (0.3, 0.97, 1.05, 3.0):
            d = d0 * (target / ex0)
            up, lo = _gauge_c(h, n, d, 1.0 / np.diag(h))
            # the reference's own accuracy: its search stops at 1e-12 in ln(beta), a level's
            # relative error ~1e-10; the bounds carry a 1e-10 rounding margin
            assert lo <= target * (1 + 1e-8) and up >= target * (1 - 1e-8), (lo, target, up)
            if up > 0.9:
                searched += 1
                worst = max(worst, (up - lo) / up)
    assert searched >= 60
    assert worst <= 1e-3, worst


def _sound(r: dict) -> bool:
    """Every claim within the flight's promise holds: the checked cycles, and the unchecked ones
    while |f| stayed below its ceiling (tools/flight_audit.py counts the others apart)."""
    return r["level"] <= 1 + TOL and max(r["single"]) <= 1 + TOL and max(r["tight"]) <= 1 + TOL


# The truths the flight is not told. Measured on the paper's law before the self-check (the old
# flight, same cases): levels up to 1.9 (4x), 2.7 (5 q leak); the strong ones (a 30 % thrust error,
# 10 deg of pointing, a 50 q leak) far above any ceiling; a 1 cm/s impulse stays inside the paper's
# large sets (not a violation there: the box law's SIL test has one).
MISMATCH = {
    "disturbance_4x": dict(extra_q_factor=4.0),
    "leak_5q": dict(extra_accel_kmps2=(0.0, 1e-7, 0.0)),
    "thrust_30pc": dict(thrust_scale=1.3),
    "pointing_10deg": dict(thrust_pointing_deg=10.0),
    "leak_50q": dict(extra_accel_kmps2=(0.0, 1e-6, 0.0)),
    "impulse_1cmps": dict(impulse_step=60, impulse_dv_kmps=(0.0, 1e-5, 0.0)),
}
CONFIGS = {
    "paper": dict(),
    "west_a0.8_T10": dict(lambda_deg=-120.0, alpha=0.8, period_s=10.0),
    # T = 600 s: its steady set is 4x the paper's; a ceiling of 4 q fits the 50 km region
    "east_a1.2_T600": dict(lambda_deg=170.0, alpha=1.2, period_s=600.0, max_dev_vel_kmps=0.02, q_adapt_max=4.0),
    "gaps_invalid": dict(gap_every=7, invalid_every=11, adversary="random"),
}
# What the flight must notice (exact fixes, worst-case adversaries: measured, tools/flight_audit.py):
# at least one inconsistent fix; for the strong ones, the ceiling too (the claim withdrawn).
NOTICED = {("disturbance_4x", c) for c in ("paper", "west_a0.8_T10", "east_a1.2_T600")} | \
          {("leak_5q", c) for c in ("paper", "west_a0.8_T10", "east_a1.2_T600")}
CEILING = {(k, c) for k in ("thrust_30pc", "pointing_10deg", "leak_50q")
           for c in ("paper", "west_a0.8_T10", "east_a1.2_T600")}


@pytest.mark.parametrize("config", CONFIGS, ids=list(CONFIGS))
@pytest.mark.parametrize("kind", MISMATCH, ids=list(MISMATCH))
def test_exact_fixes_no_claim_misses_the_truth(kind, config):
    """Exact fixes: no cycle reported as guaranteed has the truth outside its claim, and the
    departures the old flight missed are noticed."""
    case = Case(steps=240, nav_scale=0.0, **{"adversary": "worst_lon", **CONFIGS[config], **MISMATCH[kind]})
    r = audit(case)
    assert _sound(r), (kind, config, r["level"], max(r["single"]), max(r["tight"]))
    if (kind, config) in NOTICED | CEILING:
        assert r["inconsistent"] >= 1, (kind, config, r)
    if (kind, config) in CEILING:
        assert r["ceiling"] >= 1 and r["guaranteed"] < r["cycles"] // 2, (kind, config, r)


@pytest.mark.parametrize("kind", MISMATCH, ids=list(MISMATCH))
def test_bounded_navigation_errors_claim_holds(kind):
    """Navigation errors at their told bound (worst-case directions): a departure smaller than the
    fix's error set cannot be told from noise; the claim covers that band."""
    for config in ("paper", "west_a0.8_T10"):
        case = Case(steps=240, nav_scale=1.0, **{"adversary": "worst_x", **CONFIGS[config], **MISMATCH[kind]})
        r = audit(case)
        assert _sound(r), (kind, config, r["level"], max(r["single"]), max(r["tight"]))


@pytest.mark.parametrize("age", [0.5, 1.0])
@pytest.mark.parametrize("factor", [2.5, 4.0, 9.0])
def test_aged_fixes_hold_up_to_the_ceiling(age, factor):
    """Fixes T/2 and T old, exact, a disturbance 2.5-9 times the budget (below the ceiling, 10):
    the disturbance over a fix's age, which no fix sees, is covered at the ceiling (found by the
    red team: with it at q_used, a restart out of SAFE missed the truth at level 3.2, checked cycles
    by 1-2 %)."""
    for adv in ("worst_x", "worst_vx", "random"):
        case = Case(adversary=adv, extra_q_factor=factor, nav_scale=0.0, steps=240, fix_age_frac=age)
        r = audit(case)
        assert _sound(r), (adv, age, factor, r["level"], max(r["single"]), max(r["tight"]))


def test_matching_truth_is_never_inconsistent():
    """Where the truth is what the flight is told (|f| <= q + q_lin, errors at their bound), no fix
    may be called inconsistent: the check is not a false alarm."""
    for adv in ("worst_x", "worst_lat", "random"):
        r = audit(Case(steps=300, adversary=adv, extra_q_factor=1.0, nav_scale=1.0))
        assert r["inconsistent"] == 0 and r["adapted"] == 0, (adv, r)
        assert _sound(r)


def _sil(tmp_path, name: str, truth: str, days: float = 1.0, extra: str = "", epoch: str = "",
         lambda_deg: float | None = None) -> tuple[int, dict]:
    text = (ROOT / "sil" / "scenarios" / "station_keeping_1y.toml").read_text()
    text = text.replace('name = "station_keeping_1y"', f'name = "{name}"') + extra + "\n[truth]\n" + truth + "\n"
    if epoch:
        text = text.replace('epoch = "2026-03-20T00:00:00Z"', f'epoch = "{epoch}"')
    if lambda_deg is not None:
        text = text.replace("[control]\n", f"[control]\nlambda_deg = {lambda_deg!r}\n", 1)
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    out = tmp_path / f"out_{name}"
    p = subprocess.run([sys.executable, "-m", "sil.run", "--scenario", str(path), "--duration-days", str(days),
                        "--out", str(out), "--quiet"], cwd=ROOT, capture_output=True, text=True, timeout=900)
    return p.returncode, json.loads((out / "summary.json").read_text())


@pytest.mark.parametrize("name,truth,epoch,lam", [
    ("leak", "extra_accel_rtn_kmps2 = [0.0, 1e-9, 0.0]", "", None),
    ("thrust", "thrust_scale = 1.03\nthrust_pointing_deg = 0.5", "", None),
    ("radial_leak_sep_117E", "extra_accel_rtn_kmps2 = [1e-9, 0.0, 5e-10]", "2026-09-22T00:00:00Z", 117.0),
])
def test_sil_box_law_mismatch_exact_fixes(tmp_path, name, truth, epoch, lam):
    """The box law in the SIL, a truth the flight is not told (at 45 deg E in March, and at 117 deg
    E, the largest longitude acceleration, in the September eclipse season): 0 steps outside a
    guaranteed set (before the self-check: 86,371 and 2,813 of 86,400 over 60 days), noticed, exit 0."""
    rc, s = _sil(tmp_path, name, truth, days=1.2, epoch=epoch, lambda_deg=lam)  # first arcs after day 1
    assert s["steps_outside_guaranteed_set"] == 0, s["self_check"]
    assert s["node_counters"]["inconsistent_fixes"] >= 1
    assert rc == 0


def test_sil_unseen_navigation_bias_is_not_certified(tmp_path):
    """A navigation bias 20 times the told bound moves every fix alike: no fix can reveal it, the
    claims miss the truth, and the runner says so (exit 1, summary and stderr)."""
    rc, s = _sil(tmp_path, "bias", "[truth.navigation]\nbias_pos_km = [0.0, 0.02, 0.0]", days=0.2,
                 extra="\n[navigation]\npos_err_km = 0.001\nvel_err_kmps = 1e-6\n")
    assert s["steps_outside_guaranteed_set"] > 0
    assert rc == 1
