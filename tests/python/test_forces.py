"""Force models of the SIL plant against independent checks."""
from __future__ import annotations

import math
from datetime import UTC, datetime

import numpy as np
import pytest
import scipy.special
from scipy.integrate import solve_ivp

from sil import forces


def potential(r, degree, order, gm=forces.GM_EGM96_KM3PS2, radius=forces.R_EGM96_KM):
    """U = GM/r sum_n (R/r)^n sum_m P_nm(sin phi) (C cos m lon + S sin m lon), with scipy's
    associated Legendre functions (the Condon-Shortley phase removed) — an independent route
    to the field that the V/W recursion computes."""
    c, s = forces.unnormalized(degree, order)
    x, y, z = r
    rr = np.linalg.norm(r)
    sphi = z / rr
    lon = math.atan2(y, x)
    total = 0.0
    for n in range(degree + 1):
        for m in range(min(n, order) + 1):
            pnm = (-1) ** m * scipy.special.lpmv(m, n, sphi)
            total += (radius / rr) ** n * pnm * (c[n, m] * math.cos(m * lon) + s[n, m] * math.sin(m * lon))
    return gm / rr * total


@pytest.mark.parametrize("r", [[42164.0, 0.0, 0.0], [29814.6, 29814.6, 50.0], [-3000.0, 5000.0, 4000.0],
                               [6500.0, -1200.0, -2500.0]])
def test_harmonics_match_potential_gradient(r):
    r = np.array(r)
    g = forces.Gravity(4, 4)
    a = g.accel(r)
    h = 1e-3 * np.linalg.norm(r) / 7000.0
    num = np.array([(potential(r + h * e, 4, 4) - potential(r - h * e, 4, 4)) / (2 * h) for e in np.eye(3)])
    # Central differences of a smooth potential: truncation ~ h^2 |U'''| ~ 1e-10 relative;
    # rounding ~ eps |U| / h ~ 1e-11 relative. 1e-8 relative to |a| leaves margin.
    assert np.max(np.abs(a - num)) < 1e-8 * np.linalg.norm(a)
    # and the non-central part is J2-sized: between 0.1 and 3 times 1.5 J2 (R/r)^2 of the central term
    central = -forces.GM_EGM96_KM3PS2 * r / np.linalg.norm(r) ** 3
    frac = np.linalg.norm(a - central) / np.linalg.norm(central)
    j2_scale = 1.5 * 1.0826e-3 * (forces.R_EGM96_KM / np.linalg.norm(r)) ** 2
    assert 0.1 * j2_scale < frac < 3.0 * j2_scale


def inertial_rhs(gravity):
    def rhs(_t, y):
        return np.concatenate([y[3:], gravity.accel(y[:3])])
    return rhs


def test_point_mass_orbit_is_periodic_and_conserves_energy():
    g = forces.Gravity(0, 0)
    a = 26000.0
    e = 0.3
    mu = forces.GM_EGM96_KM3PS2
    rp = a * (1 - e)
    vp = math.sqrt(mu * (1 + e) / rp)
    y0 = np.array([rp, 0.0, 0.0, 0.0, vp * math.cos(0.4), vp * math.sin(0.4)])
    period = 2 * math.pi * math.sqrt(a**3 / mu)
    sol = solve_ivp(inertial_rhs(g), (0, period), y0, method="DOP853", rtol=1e-12, atol=1e-10, dense_output=True)
    yT = sol.y[:, -1]
    # Kepler: after one period the state returns (integrator tolerance 1e-12 over one orbit)
    assert np.linalg.norm(yT[:3] - y0[:3]) < 1e-6 * a
    energy = [0.5 * y[3:] @ y[3:] - mu / np.linalg.norm(y[:3]) for y in sol.sol(np.linspace(0, period, 50)).T]
    assert np.ptp(energy) < 1e-10 * abs(energy[0])


def test_j2_gives_textbook_node_regression():
    # dOmega/dt = -3/2 n J2 (R/p)^2 cos i (e.g. Vallado, Fundamentals of Astrodynamics, eq. 9-41)
    g = forces.Gravity(2, 0, zonal_only=True)
    mu = forces.GM_EGM96_KM3PS2
    j2 = -g.c[2, 0]
    a, inc = 7000.0, math.radians(50.0)
    v = math.sqrt(mu / a)
    y0 = np.array([a, 0.0, 0.0, 0.0, v * math.cos(inc), v * math.sin(inc)])
    days = 2.0
    ts = np.linspace(0, days * 86400, 400)
    sol = solve_ivp(inertial_rhs(g), (0, ts[-1]), y0, method="DOP853", rtol=1e-11, atol=1e-9, t_eval=ts)
    h = np.cross(sol.y[:3].T, sol.y[3:].T)
    node = np.unwrap(np.arctan2(h[:, 0], -h[:, 1]))
    rate = np.polyfit(ts, node, 1)[0]
    n = math.sqrt(mu / a**3)
    ref = -1.5 * n * j2 * (forces.R_EGM96_KM / a) ** 2 * math.cos(inc)
    # Osculating vs mean elements differ at O(J2) ~ 1e-3; short-period terms average out over
    # ~30 orbits: 1 % agreement.
    assert rate == pytest.approx(ref, rel=0.01)


def test_sun_and_moon_ephemeris_sanity():
    def at(iso):
        jd = forces.julian_date(datetime.fromisoformat(iso).replace(tzinfo=UTC))
        return forces.sun_eci_km(jd + forces.TT_MINUS_UTC_S / 86400), forces.moon_eci_km(jd + forces.TT_MINUS_UTC_S / 86400)

    def dec(v):
        return math.degrees(math.asin(v[2] / np.linalg.norm(v)))

    sun, _ = at("2026-06-21T08:24:00")  # June solstice 2026 (08:24 UTC)
    assert dec(sun) == pytest.approx(23.436, abs=0.02)
    sun, _ = at("2026-03-20T14:46:00")  # March equinox 2026 (14:46 UTC)
    # equator of date: declination 0 up to the series' ~0.1 deg in longitude (x 0.4 in dec)
    assert abs(dec(sun)) < 0.05
    dists = [np.linalg.norm(at(f"2026-{m:02d}-15T00:00:00")[0]) / forces.AU_KM for m in range(1, 13)]
    assert 0.983 < min(dists) and max(dists) < 1.017
    moon = [at(f"2026-01-{d:02d}T00:00:00")[1] for d in range(1, 31)]
    md = [np.linalg.norm(m) for m in moon]
    assert 356000 < min(md) and max(md) < 407000
    assert max(abs(dec(m)) for m in moon) < 29.0


def test_srp_magnitude_and_shadow():
    r_sun = np.array([forces.AU_KM, 0.0, 0.0])
    lit = forces.srp(np.array([42164.0, 0.0, 0.0]), r_sun, 1.3, 0.02)
    expect = forces.P_SUN_NPM2 * 1.3 * 0.02 * 1e-3 * (forces.AU_KM / (forces.AU_KM - 42164.0)) ** 2
    assert np.linalg.norm(lit) == pytest.approx(expect, rel=1e-12)
    assert lit[0] < 0  # pushed away from the Sun
    assert np.all(forces.srp(np.array([-42164.0, 1000.0, 0.0]), r_sun, 1.3, 0.02) == 0.0)
    assert np.linalg.norm(forces.srp(np.array([-42164.0, 7000.0, 0.0]), r_sun, 1.3, 0.02)) > 0
