"""The onboard guarantee under adversaries, on the real flight step (gss-node --pipe) against an
independent plant (tools/flight_audit.py: scipy matrix exponentials of seed 000's linear model, or
eq. (5) itself integrated by DOP853).

Every cycle the flight software reports as guaranteed must have the true state inside the
ellipsoid and inside every interval of both families, the geographic ones for the true longitude,
latitude and radius. Tolerance 1e-9: the reported numbers are printed with 17 digits, and the
level (Z - c)^T H^-1 (Z - c) is solved in double precision with H conditioned ~1e6 (the flight
code inflates its own shapes for its rounding).
"""
from __future__ import annotations

import pytest
from conftest import ROOT  # noqa: F401  (puts the project on sys.path)

from tools.flight_audit import Case, audit, grid_cases

TOL = 1e-9


def worst_use(r: dict) -> float:
    return max(r["level"], max(r["single"]), max(r["tight"]))


def assert_sound(r: dict, case: Case, min_guaranteed: float = 0.9):
    assert r["level"] <= 1 + TOL, (case, r["level"])
    for fam in ("single", "tight"):
        for name, use in zip(("x", "y", "z", "vx", "vy", "vz", "lon", "lat", "radius"), r[fam], strict=True):
            assert use <= 1 + TOL, (case, fam, name, use)
    assert r["guaranteed"] >= min_guaranteed * r["cycles"], (case, r["guaranteed"], r["cycles"])


GRID = grid_cases(steps=150)


@pytest.mark.parametrize("case", GRID, ids=[f"{c.lambda_deg:g}-a{c.alpha:g}-T{c.period_s:g}-{c.adversary}-age{c.fix_age_frac:g}"
                                            for c in GRID])
def test_soundness_grid_off_the_paper(case):
    """lambda -120..179 deg, alpha 0.8..1.2, s x0.3..x3, tau 1000..5000 s, T 5..1200 s; worst-case
    adversaries along each of the nine outputs, random ones, and fixes 0, T/2, T old."""
    assert_sound(audit(case), case)


def test_the_audit_can_fail():
    """The check is not vacuous: navigation errors three times the bound the flight is told, which
    no fix can reveal (the truth sits outside the fix's own set from the first fix on), must be
    caught. (A disturbance twice the budget no longer is a test of the audit: the flight's own
    self-check catches it and withdraws its claim, tests/python/test_self_check.py.)"""
    r = audit(Case(adversary="worst_x", nav_scale=3.0, steps=300))
    assert worst_use(r) > 1.2


@pytest.mark.parametrize("age", [0.5, 1.0])
@pytest.mark.parametrize("q_factor", [0.0, 1.0])
def test_aged_fixes(age, q_factor):
    """The audit's case: X0 = (20, -30, 10) km, V0 = (5, 3, -2) m/s, fixes T/2 or T old, with
    no disturbance and with the full budget (before: 77 of 198 cycles outside, level 7e4)."""
    for adv in ("worst_x", "worst_lon", "random"):
        case = Case(z0=(20.0, -30.0, 10.0, 5e-3, 3e-3, -2e-3), fix_age_frac=age, extra_q_factor=q_factor,
                    adversary=adv, steps=200)
        assert_sound(audit(case), case)


def test_fix_ages_varying_cycle_to_cycle():
    """Ages drawn anew each cycle in [0, T], with gaps and invalid fixes mixed in."""
    for adv in ("worst_x", "worst_radius", "random"):
        case = Case(fix_age_frac=1.0, fix_age_jitter=True, adversary=adv, gap_every=11, invalid_every=13,
                    steps=250, seed=7)
        assert_sound(audit(case), case, min_guaranteed=0.7)


@pytest.mark.parametrize("method", ["paper", "scaled_trace", "normalized"])
def test_every_rule_and_family_under_faults(method):
    """Gaps (the actuator holds the command), invalid fixes (commands from the propagated centre)
    and saturation (a thrust limit below the transient's command) under every rule: both
    families stay sound (before: the tight family ignored the extra under the forward rules)."""
    for kw in (dict(gap_every=5), dict(invalid_every=4), dict(gap_every=9, invalid_every=7),
               dict(umax_kmps2=2e-6, z0=(30.0, -20.0, 10.0, 2e-3, 0.0, 0.0))):
        for adv in ("worst_x", "worst_lat"):
            # the paper's rule: its steady set (34 km) fits the 50 km region at q, not at 10 q
            case = Case(method=method, adversary=adv, steps=200, q_adapt_max=1.0 if method == "paper" else 10.0, **kw)
            r = audit(case)
            assert_sound(r, case, min_guaranteed=0.5)
            if "umax_kmps2" in kw:
                assert r["saturated"] > 5 and r["inflated"] > 5  # the deficit was absorbed
            else:
                assert r["inflated"] > 10  # gaps / propagated commands were absorbed


@pytest.mark.parametrize("z0", [(49.9, 0.0, 0.0), (0.0, 49.9, 0.0), (0.0, 0.0, 49.9), (28.8, 28.8, 28.8)],
                         ids=["radial-at-45E", "tangential-at-45E", "normal", "diagonal"])
@pytest.mark.parametrize("plant", ["linear", "nonlinear"])
def test_geography_from_the_region_edge(z0, plant):
    """Fixes at the validity region's edge, the bound started there: the true longitude (atan2),
    latitude (asin) and radius (norm) inside their intervals from the start cycle on (before:
    radius 11-18x outside its linearized interval, longitude 4x)."""
    import math
    lam = math.radians(45.0)
    # z0 given in the station frame (radial, tangential, normal): rotate to Greenwich.
    x = (math.cos(lam) * z0[0] - math.sin(lam) * z0[1], math.sin(lam) * z0[0] + math.cos(lam) * z0[1], z0[2])
    case = Case(z0=(*x, 0.0, 0.0, 0.0), adversary="worst_radius", plant=plant, steps=30 if plant == "nonlinear" else 200)
    assert_sound(audit(case), case)


def test_nonlinear_plant_leaving_the_region():
    """Eq. (5) itself from 35 km moving outward at 0.05 km/s (drifting while SAFE, guaranteed from
    the first usable fix, then outside the 50 km region): the linearization term covers every
    guaranteed period, and no bound is reported outside."""
    case = Case(z0=(35.0, 0.0, 0.0, 0.05, 0.0, 0.0), plant="nonlinear", adversary="random", steps=60)
    r = audit(case)
    assert_sound(r, case, min_guaranteed=0.0)
    assert r["outside"] > 0 and r["guaranteed"] > 0


def test_zero_thrust_claims_no_guarantee():
    """Thrusters inhibited: the law is not flying, so no cycle may be reported as guaranteed
    (before: bound_valid = 1 on hundreds of free-drift steps with the state outside)."""
    r = audit(Case(inhibit_from=0, steps=100, adversary="random"))
    assert r["guaranteed"] == 0
    r = audit(Case(inhibit_from=50, steps=150, adversary="random"))
    assert 0 < r["guaranteed"] < 50
    assert_sound(r, Case(), min_guaranteed=0.0)


def test_grid_spans_the_ranges():
    """The grid is what the docstring says (a guard against quietly shrinking it)."""
    lam = {c.lambda_deg for c in GRID}
    per = {c.period_s for c in GRID}
    alpha = {c.alpha for c in GRID}
    assert min(lam) <= -120 and max(lam) >= 179
    assert min(per) <= 5 and max(per) >= 1200
    assert min(alpha) <= 0.8 and max(alpha) >= 1.2
    assert {c.fix_age_frac for c in GRID} == {0.0, 0.5, 1.0}


@pytest.mark.parametrize("period_s,max_dev_vel", [(60.0, 0.1), (600.0, 0.02), (1200.0, 0.01)])
def test_linearization_term_covers_the_whole_period(period_s, max_dev_vel):
    """q_lin must bound the remainder of the point-mass gravity g(r_S + X) - g(r_S) - Dg X over
    every state one period can reach from inside the region, not only at the region's edge
    (before: taken at 50 km, 25 % too small at the 56 km a 60 s period reaches at 0.1 km/s).
    From the edge, the velocity at its bound and outward, a command of the largest norm the law
    can give from inside the region (or the thrust limit) pushing outward, and the disturbance
    bound q pushing outward too, integrate eq. (5) over one period and evaluate the true
    remainder along the way."""
    import numpy as np
    import scipy.integrate

    from gsscommon.model import MU_KM3PS2, RATE_RADPS
    from tools.flight_audit import PipeNode

    case = Case(period_s=period_s, max_dev_vel_kmps=max_dev_vel)
    node = PipeNode(case.flags())
    try:
        q_lin, x_reach, r_st, u_bound = node.q_lin, node.x_reach, node.r_station, node.u_bound
    finally:
        node.close()
    r_s = float(np.linalg.norm(r_st))
    e_r = r_st / r_s
    w = np.array([0.0, 0.0, RATE_RADPS])

    def gravity(r):
        return -MU_KM3PS2 * r / np.linalg.norm(r) ** 3

    def jac(r):
        n = np.linalg.norm(r)
        return MU_KM3PS2 * (3.0 * np.outer(r, r) / n ** 5 - np.eye(3) / n ** 3)

    dg = jac(r_st)
    worst_rem = 0.0
    worst_x = 0.0
    for direction in (e_r, -e_r, np.array([-e_r[1], e_r[0], 0.0]), np.array([0.0, 0.0, 1.0])):
        x0 = (case.max_dev_pos_km + case.nav_pos_err_km) * direction
        v0 = (max_dev_vel + case.nav_vel_err_kmps) * direction
        u = (u_bound + case.q_kmps2) * direction

        def rhs(_, s, u=u):
            r, v = s[:3], s[3:]
            return np.concatenate([v, gravity(r) - 2 * np.cross(w, v) - np.cross(w, np.cross(w, r)) + u])
        sol = scipy.integrate.solve_ivp(rhs, (0.0, period_s), np.concatenate([r_st + x0, v0]), method="DOP853",
                                        rtol=1e-12, atol=1e-12, dense_output=True)
        for t in np.linspace(0.0, period_s, 200):
            r = sol.sol(t)[:3]
            x = r - r_st
            rem = np.linalg.norm(gravity(r) - gravity(r_st) - dg @ x)
            worst_rem = max(worst_rem, rem)
            worst_x = max(worst_x, float(np.linalg.norm(x)))
    assert worst_x <= x_reach, (worst_x, x_reach)
    assert worst_rem <= q_lin, (worst_rem, q_lin)
