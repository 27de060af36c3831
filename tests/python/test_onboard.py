"""The onboard orbit model of the box law (fsw/src/gss_orbit.c, through sil/onboard.py) against
independent implementations: the plant's Python series and forces (sil/forces.py, libm
trigonometry), the plant's compiled analytic mode, and the plant with DE421 (the residual the
box law's guarantee assumes)."""
from __future__ import annotations

import math
import subprocess
import sys
import tomllib
from datetime import UTC, datetime

import numpy as np
import pytest
from conftest import ROOT

from sil import forces
from sil.onboard import OnboardModel, _dp, library
from sil.plant import ForceConfig, Frame, Plant

EPOCH = datetime(2026, 3, 20, tzinfo=UTC)


@pytest.fixture(scope="module")
def model():
    return OnboardModel(EPOCH)


def test_bodies_match_the_series_of_the_plant(model):
    """The Sun and Moon of the onboard series (own trigonometry in degrees) against the same
    series in Python (libm in radians), rotated by the same Greenwich angle. Both evaluate the
    same formulas; the arguments reach 1.3e5 deg within the century, so the two reductions
    differ by ~1e-13 deg: 1e-12 relative is their rounding, not the series' accuracy."""
    frame = Frame.at(EPOCH)
    for t in np.linspace(0.0, 400 * 86400.0, 9):
        jd = frame.jd0_tt + t / 86400.0
        sun, moon = model.bodies(t)
        ref_sun = forces.eci_to_greenwich(forces.sun_eci_km(jd), frame.theta(t))
        ref_moon = forces.eci_to_greenwich(forces.moon_eci_km(jd), frame.theta(t))
        assert np.linalg.norm(sun - ref_sun) <= 1e-12 * np.linalg.norm(ref_sun)
        assert np.linalg.norm(moon - ref_moon) <= 1e-12 * np.linalg.norm(ref_moon)


def test_accelerations_match_the_analytic_plant(model):
    """At 40 random states within 100 km and 10 m/s of the station: the onboard model equals the
    plant's compiled analytic mode (the same equations, libm there). Measured 7e-19 km/s^2 on
    accelerations of ~1e-8 (the series' arguments, as above); bound 1e-17. The plant's exact
    conical shadow differs from the onboard chord model only in the penumbra, which these states
    are not in at these times (checked: nu = 1 for all)."""
    plant = Plant(ForceConfig(gravity_degree=4, gravity_order=4, sun=True, moon=True, srp=True, cr=1.3,
                              area_to_mass_m2pkg=0.02, ephemeris="analytic"), EPOCH, 45.0)
    rng = np.random.default_rng(7)
    zero = np.zeros(3)
    checked = 0
    for _ in range(40):
        t = float(rng.uniform(0.0, 365 * 86400.0))
        r = plant.r_station + rng.uniform(-100.0, 100.0, 3)
        v = rng.uniform(-1e-2, 1e-2, 3)
        sun, _ = model.bodies(t)
        if plant_shadow(r, sun) not in (0.0, 1.0):
            continue
        assert np.max(np.abs(plant.accel(t, r, v, zero) - model.accel(t, r, v))) <= 1e-17
        checked += 1
    assert checked >= 35  # a penumbra lasts minutes a day: nearly every state is compared


def plant_shadow(r, sun):
    return forces.shadow_conical(np.asarray(r), np.asarray(sun))


def test_shadow_against_the_exact_conical_function():
    """Across a penumbra, the onboard shadow (the Earth's limb as a chord, the quintic for the
    segment's area) against the exact conical function of the plant: within 0.015 (the quintic's
    0.0129 plus the chord's < 0.4 % at GEO), exact in sunlight and umbra."""
    lib = library()
    sun = np.array([forces.AU_KM, 0.0, 0.0])
    r_geo = 42164.0
    worst = 0.0
    for ang in np.linspace(math.radians(170.0), math.radians(190.0), 4001):
        r = r_geo * np.array([math.cos(ang), math.sin(ang), 0.0])
        exact = plant_shadow(r, sun)
        ours = lib.gss_orbit_shadow(_dp(np.ascontiguousarray(r)), _dp(np.ascontiguousarray(sun)))
        if exact in (0.0, 1.0):
            assert ours == exact
        worst = max(worst, abs(ours - exact))
    assert 0.0 < worst <= 0.015


def test_station_radius_of_the_full_field(model):
    """The station radius of the onboard field (EGM96 4x4) at 45 deg E: where the radial field
    balances the centrifugal acceleration, checked by evaluating the onboard acceleration there
    (its radial part vanishes to the Newton tolerance 1e-9 km times the radial stiffness 3 eps^2)."""
    r_s = model.station_radius(45.0)
    lam = math.radians(45.0)
    # the third-body and SRP terms are not part of the equilibrium: the field only
    field = OnboardModel(EPOCH, srp=False, sun=False, moon=False)
    a = field.accel(0.0, r_s * np.array([math.cos(lam), math.sin(lam), 0.0]))
    assert abs(a @ np.array([math.cos(lam), math.sin(lam), 0.0])) <= 1e-15
    assert 0.45 <= r_s - 42164.17 <= 0.60  # J2 ~0.52 km, the tesserals a few metres


def test_residual_is_below_the_box_law_q():
    """The residual the box law's guarantee assumes: the plant (DE421, every force) minus the
    onboard model, measured by tools/onboard_model.py every 60 s through the autumn eclipse
    season (days 180-195 of the scenario's year, where the year's largest error is: the analytic
    Sun moves the shadow's edge). station_keeping_1y's q is 3x the year's largest error; here the
    largest must stay below q / 2."""
    from tools.onboard_model import measure
    q = tomllib.loads((ROOT / "sil/scenarios/station_keeping_1y.toml").read_text())["control"]["q_kmps2"]
    res = measure(45.0, datetime(2026, 9, 16, tzinfo=UTC), 15.0, 60.0, 0.05)
    assert 1e-12 < res["max_error_kmps2"] < 0.5 * q


def test_onboard_model_cli():
    ok = subprocess.run([sys.executable, "-m", "tools.onboard_model", "--help"], cwd=ROOT, capture_output=True,
                        text=True, timeout=60)
    assert ok.returncode == 0 and "q_res" in ok.stdout
    for args, needle in ((["--days", "0"], "--days"), (["--epoch", "noon"], "--epoch"),
                         (["--step-s", "nan"], "--step-s")):
        bad = subprocess.run([sys.executable, "-m", "tools.onboard_model", *args], cwd=ROOT, capture_output=True,
                             text=True, timeout=60)
        assert bad.returncode == 2 and needle in bad.stderr


def test_rk4_step_local_error_against_an_adaptive_integration(model):
    """gss_orbit_rk4 (fsw/include/internal/gss_orbit.h): one 60 s step from a GEO state against
    scipy's DOP853 on the same model's acceleration (rtol 1e-13; it agrees with Radau at 1e-12 and
    with itself at rtol 1e-10 to 1e-15 km over such an arc: its own error is negligible). The
    classical RK4's local error is O(h^5 |y^(5)|) ~ 60^5 eps^5 r_S ~ 4e-12 km at GEO (measured:
    3.6e-12 km); 1e-10 km leaves a factor 25, and a first-order (Euler) step misses by ~1e-2 km."""
    import ctypes

    from scipy.integrate import solve_ivp
    lib = library()
    lib.gss_orbit_rk4.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double,
                                  ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_double)]
    r_s = model.station_radius(45.0)
    lam = math.radians(45.0)
    for t0 in (0.0, 3.7 * 86400.0):
        y = np.array([r_s * math.cos(lam), r_s * math.sin(lam), 5.0, 1e-4, -2e-4, 3e-4])
        ref = solve_ivp(lambda t, s: np.concatenate([s[3:], model.accel(t, s[:3], s[3:])]), (t0, t0 + 60.0), y,
                        method="DOP853", rtol=1e-13, atol=1e-12).y[:, -1]
        got = np.ascontiguousarray(y.copy())
        u = np.zeros(3)
        lib.gss_orbit_rk4(ctypes.addressof(model.m), t0, 60.0, _dp(got), _dp(u))
        err = np.linalg.norm(got[:3] - ref[:3])
        assert 0.0 < err < 1e-10, err  # (exactly 0 would mean the two are not independent)
