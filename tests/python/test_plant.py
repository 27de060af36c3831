"""The SIL plant: the compiled core against independent computations (skyfield's own DE421
positions, precession and sidereal time; the Python force models; scipy's DOP853 reference),
and the accuracy that must not depend on the control period."""
from __future__ import annotations

import math
from datetime import UTC, datetime

import numpy as np
import pytest

from sil import forces
from sil.plant import De421, ForceConfig, Plant, PlantError, precession_iau1976

EPOCH = datetime(2026, 3, 20, tzinfo=UTC)  # the shipped scenarios' epoch (an eclipse season)
ALL = dict(gravity_degree=4, gravity_order=4, sun=True, moon=True, srp=True)


def skyfield_ts():
    from skyfield.api import load
    return load.timescale(builtin=True)


def r3(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])


@pytest.mark.parametrize("days", [0.0, 0.37, 45.2, 300.9])
def test_compiled_de421_matches_skyfields_own_positions(days):
    """The C core's Chebyshev evaluation against skyfield's geometric Earth->Sun and Earth->Moon
    vectors at the same TDB, brought into the Greenwich frame with the run's frame."""
    plant = Plant(ForceConfig(**ALL, ephemeris="de421"), EPOCH, 45.0)
    t = days * 86400.0
    sun_g, moon_g, _ = plant._core.bodies(t, plant.r_station)
    to_g = r3(plant.frame.theta(t)) @ plant.frame.precession
    ts = skyfield_ts()
    eph = De421.kernel()
    when = ts.tdb_jd(plant.frame.jd0_tt, t / 86400.0)  # two-part, as the core keeps its time
    sun_ref = to_g @ (eph["sun"] - eph["earth"]).at(when).position.km
    moon_ref = to_g @ (eph["moon"] - eph["earth"]).at(when).position.km
    # The same Chebyshev data evaluated twice. What separates them is the time: jplephem takes the
    # offset into the interval in seconds from J2000 (~8.3e8 s, rounded to ~1.2e-7 s), the core in
    # days from the interval's start; the Earth-Sun vector moves 30 km/s, 3.6e-6 km per 1.2e-7 s
    # (measured at most 1.1e-5 km at these dates), the Earth-Moon one ~1 km/s (3.6e-7 km).
    assert np.linalg.norm(sun_g - sun_ref) < 3e-5
    assert np.linalg.norm(moon_g - moon_ref) < 1e-6


def test_precession_matches_skyfield():
    """IAU 1976 (ours) against skyfield's IAU 2006 precession with the ICRS frame bias. They differ
    by the bias (23 mas, 1.1e-7 rad) and by IAU 2000's correction to the precession rate in
    longitude (-0.30"/century: 0.08" = 3.7e-7 rad by 2026, ~0.4 of it in any matrix element);
    measured 2.8e-7 at the epoch, so 6e-7 bounds both with margin."""
    from skyfield.framelib import ICRS_to_J2000
    from skyfield.precessionlib import compute_precession as precession_2006

    jd = forces.julian_date(EPOCH) + forces.TT_MINUS_UTC_S / 86400.0
    ours = precession_iau1976(jd)
    theirs = precession_2006(jd) @ ICRS_to_J2000
    assert np.max(np.abs(ours - theirs)) < 6e-7
    assert np.max(np.abs(ours - np.eye(3))) > 1e-3  # 26 years of precession (0.36 deg) are in it


def test_gmst_matches_skyfield():
    """IAU 1982 GMST against skyfield's (IAU 2006, from the Earth rotation angle) at the same UT1:
    the 2006 expression carries the same precession-rate correction as above (3.7e-7 rad by
    2026, 4.3e-7 by 2030; measured 2.8e-7 and 3.4e-7), so 6e-7 rad."""
    ts = skyfield_ts()
    for iso in ("2026-03-20T00:00:00", "2030-07-01T12:34:56"):
        dt = datetime.fromisoformat(iso).replace(tzinfo=UTC)
        jd = forces.julian_date(dt)
        theirs = ts.ut1_jd(jd).gmst / 24.0 * 2.0 * math.pi
        diff = (forces.gmst_rad(jd) - theirs + math.pi) % (2 * math.pi) - math.pi
        assert abs(diff) < 6e-7


@pytest.mark.parametrize("ephemeris", ["de421", "analytic"])
def test_compiled_forces_equal_the_python_forces(ephemeris):
    """Two implementations of the same equations (C core, sil/forces.py) at random states and
    times, in sunlight, penumbra and umbra: the total acceleration (~2.2e-4 km/s^2) agrees to
    rounding, 1e-17 km/s^2 (4e-14 relative) with margin."""
    fast = Plant(ForceConfig(**ALL, ephemeris=ephemeris), EPOCH, 45.0)
    ref = Plant(ForceConfig(**ALL, ephemeris=ephemeris), EPOCH, 45.0, mode="reference")
    rng = np.random.default_rng(3)
    nus = []
    for _ in range(40):
        t = float(rng.uniform(0.0, 30 * 86400.0))
        r = fast.r_station + rng.uniform(-200.0, 200.0, 3)
        v = rng.uniform(-0.01, 0.01, 3)
        u = rng.uniform(-1e-7, 1e-7, 3)
        assert np.max(np.abs(fast.accel(t, r, v, u) - ref.accel(t, r, v, u))) < 1e-17
        assert np.max(np.abs(fast.disturbance(t, r, v, u) - ref.disturbance(t, r, v, u))) < 1e-17
    # and through an eclipse: sample the shadow function over the night side of one day
    r_sun = ref.bodies_greenwich(0.0)[0]
    anti = -r_sun / np.linalg.norm(r_sun) * np.linalg.norm(fast.r_station)
    for dy in np.linspace(-8000.0, 8000.0, 81):
        r = anti + np.array([0.0, 0.0, dy])
        sun_c, _, nu_c = fast._core.bodies(0.0, r)
        nu_py = forces.shadow_conical(r, sun_c)  # the same Sun: only the shadow functions compared
        assert nu_c == pytest.approx(nu_py, abs=1e-13)
        nus.append(nu_py)
        assert np.max(np.abs(fast.accel(0.0, r, np.zeros(3), np.zeros(3)) -
                            ref.accel(0.0, r, np.zeros(3), np.zeros(3)))) < 1e-17
    assert min(nus) == 0.0 and max(nus) == 1.0 and any(0.0 < x < 1.0 for x in nus)


def test_conical_shadow_geometry():
    """Closed forms: with the Sun's centre on the Earth's limb (c = b) almost half the disc shows
    (the limb is nearly straight across a Sun 30x smaller: 0.5 within 0.02); past a + b all of it;
    inside b - a none; and the penumbra at GEO lasts ~2 a / eps ~ 2 min per side."""
    r_sun = np.array([forces.AU_KM, 0.0, 0.0])
    rn = 42164.0
    b = math.asin(forces.R_EGM96_KM / rn)
    a = math.asin(forces.R_SUN_KM / (forces.AU_KM + rn))

    def at_separation(c):  # a satellite on the night side seeing the Sun's centre at angle c from the Earth's
        # direction to the Earth's centre from the satellite is -r; rotate r so that angle(-r, d) = c
        phi = c  # d ~ +x (the Sun is far): -r at angle c from +x, r = -rn (cos c, sin c, 0)
        return np.array([-rn * math.cos(phi), -rn * math.sin(phi), 0.0])

    assert forces.shadow_conical(at_separation(b), r_sun) == pytest.approx(0.5, abs=0.02)
    assert forces.shadow_conical(at_separation(a + b + 1e-4), r_sun) == 1.0
    assert forces.shadow_conical(at_separation(b - a - 1e-4), r_sun) == 0.0
    cs = np.linspace(b - a, a + b, 50)
    nus = [forces.shadow_conical(at_separation(c), r_sun) for c in cs]
    assert all(x <= y + 1e-15 for x, y in zip(nus, nus[1:], strict=False))  # monotonic through the penumbra
    # Crossing the penumbra on an equatorial GEO orbit with the Sun in the equator (the equinox):
    # the separation c grows at the orbital rate eps, so sunlit -> umbra takes 2 a / eps (128 s);
    # the Sun's ~1e-5 rad of motion in that time and its finite distance are far below 1 %.
    eps = 7.292115e-5
    phase = np.arange(0.0, 4000.0, 0.5) * eps + math.pi - b - 0.01  # entering the shadow
    partial = [0.0 < forces.shadow_conical(rn * np.array([math.cos(p), math.sin(p), 0.0]), r_sun) < 1.0
               for p in phase]
    assert sum(partial) * 0.5 == pytest.approx(2 * a / eps, rel=0.01)


@pytest.mark.parametrize("period", [60.0, 600.0])
def test_fast_plant_matches_the_reference(period):
    """One day of free drift with every force: the compiled plant (Dormand-Prince 4(5), rtol 1e-11)
    against scipy's DOP853 at rtol 1e-13 on the Python forces. Measured 5.3e-8 km at 60 s and
    1.2e-6 km at 600 s; 1e-5 km is 8x the larger (an error of 1e-14 km/s^2 in a force would
    already move the day's end by ~4e-5 km)."""
    fast = Plant(ForceConfig(**ALL), EPOCH, 45.0)
    ref = Plant(ForceConfig(**ALL), EPOCH, 45.0, mode="reference")
    n = int(round(86400.0 / period))
    y_f = (fast.r_station.copy(), np.zeros(3))
    y_r = (ref.r_station.copy(), np.zeros(3))
    for k in range(n):
        y_f = fast.step(k * period, *y_f, np.zeros(3), period)
        y_r = ref.step(k * period, *y_r, np.zeros(3), period)
    assert np.linalg.norm(y_f[0] - y_r[0]) < 1e-5
    assert np.linalg.norm(y_f[0] - fast.r_station) > 1.0  # it drifted: the forces acted


def test_accuracy_does_not_depend_on_the_control_period():
    """The defect of the held forces: after one day of free drift the old plant was 0.53 km off
    at T = 600 s (against Basilisk). With every force at every stage the end state is the same at
    T = 10, 60 and 600 s to the integrator's tolerance: measured 1.2e-6 km, bounded by 1e-5."""
    ends = {}
    for period in (10.0, 60.0, 600.0):
        plant = Plant(ForceConfig(**ALL), EPOCH, 45.0)
        r, v = plant.r_station.copy(), np.zeros(3)
        for k in range(int(round(86400.0 / period))):
            r, v = plant.step(k * period, r, v, np.zeros(3), period)
        ends[period] = r
    assert np.linalg.norm(ends[10.0] - ends[600.0]) < 1e-5
    assert np.linalg.norm(ends[60.0] - ends[600.0]) < 1e-5


def test_command_is_held_over_the_period():
    """A constant command u over one period, central field only, against the closed form of the
    linearized motion in the rotating frame, Gamma u with Gamma = int_0^T e^{A s} ds B (scipy's
    expm, the model of gsscommon.model): the response to u is linear in u to (|dr|/r ~ 1e-9)."""
    import scipy.integrate
    import scipy.linalg

    from gsscommon.model import geo_model

    period = 60.0
    plant = Plant(ForceConfig(), EPOCH, 45.0)
    u = np.array([1e-7, -2e-7, 3e-7])
    r0 = plant.r_station.copy()
    r, v = plant.step(0.0, r0, np.zeros(3), u, period)
    r_free, v_free = plant.step(0.0, r0, np.zeros(3), np.zeros(3), period)
    _, _, a = geo_model(45.0)
    gamma, _ = scipy.integrate.quad_vec(lambda s: scipy.linalg.expm(a * s), 0.0, period, epsrel=1e-13)
    expect = gamma[:, 3:] @ u
    np.testing.assert_allclose(np.concatenate([r - r_free, v - v_free]), expect, rtol=1e-6, atol=1e-15)
    # and it is not the straight-line 1/2 u T^2: the Coriolis term bends it by ~eps T (4e-3)
    assert np.max(np.abs(r - r_free - 0.5 * u * period**2)) > 1e-4 * np.max(np.abs(r - r_free))


def test_ephemeris_out_of_range_is_an_error():
    """DE421 ends on 2053-10-09T00:00 TDB: a period that runs half a day past it is an error
    (not an extrapolation of the last Chebyshev interval), one that ends before it is not."""
    for mode in ("fast", "reference"):  # the same rule in both (jplephem alone would extrapolate)
        plant = Plant(ForceConfig(**ALL), datetime(2053, 10, 8, tzinfo=UTC), 45.0, mode=mode)
        r0 = plant.r_station.copy()
        plant.step(0.0, r0, np.zeros(3), np.zeros(3), 0.9 * 86400.0)
        with pytest.raises(PlantError, match="outside the ephemeris"):
            plant.step(0.0, r0, np.zeros(3), np.zeros(3), 1.5 * 86400.0)
        early = Plant(ForceConfig(**ALL), datetime(1850, 1, 1, tzinfo=UTC), 45.0, mode=mode)
        with pytest.raises(PlantError, match="outside the ephemeris"):
            early.accel(0.0, r0, np.zeros(3), np.zeros(3))


def test_degenerate_inputs_are_errors_or_defined():
    """A NaN time is a bad argument (not an out-of-bounds read); a position inside the Earth has
    no sunlight in both implementations (not a math domain error or a NaN)."""
    fast = Plant(ForceConfig(**ALL), EPOCH, 45.0)
    ref = Plant(ForceConfig(**ALL), EPOCH, 45.0, mode="reference")
    with pytest.raises(PlantError, match="bad argument"):
        fast.accel(float("nan"), fast.r_station, np.zeros(3), np.zeros(3))
    sun = ref.bodies_greenwich(0.0)[0]
    inside = -sun / np.linalg.norm(sun) * 5000.0  # 5,000 km from the centre, on the night side
    assert forces.shadow_conical(inside, sun) == 0.0
    assert fast._core.bodies(0.0, inside)[2] == 0.0
    np.testing.assert_allclose(fast.accel(0.0, inside, np.zeros(3), np.zeros(3)),
                               ref.accel(0.0, inside, np.zeros(3), np.zeros(3)), rtol=1e-12)


def test_bad_configuration_names_the_field():
    with pytest.raises(ValueError, match="forces.ephemeris"):
        Plant(ForceConfig(ephemeris="de440"), EPOCH, 45.0)
    with pytest.raises(ValueError, match="integrator.mode"):
        Plant(ForceConfig(), EPOCH, 45.0, mode="rk4")
    plant = Plant(ForceConfig(), EPOCH, 45.0)
    with pytest.raises(PlantError, match="bad argument"):
        plant.step(0.0, np.array([np.nan, 0.0, 0.0]), np.zeros(3), np.zeros(3), 10.0)


def test_plant_accuracy_tool_reads_a_peer(tmp_path):
    """tools.plant_accuracy on a short span, with a peer file made from the reference run's own
    positions shifted by a known 0.25 km along z: the tool must report that distance, and its
    other figures must be the ones the tests above bound."""
    import csv
    import json

    from tools import plant_accuracy

    days = 0.25
    ref = Plant(ForceConfig(**ALL), EPOCH, 45.0, mode="reference")
    positions, _ = plant_accuracy.drift(ref, 600.0, days, "ref", quiet=True)
    peer = tmp_path / "peer.csv"
    with peer.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t_s", "x_g_km", "y_g_km", "z_g_km"])
        for k, r in enumerate(positions):
            w.writerow([k * 3600.0, r[0], r[1], r[2] + 0.25])
    out = tmp_path / "out"
    assert plant_accuracy.main(["--days", str(days), "--periods", "60,600", "--peer", str(peer), "--out", str(out),
                                "--quiet"]) == 0
    res = json.loads((out / "accuracy.json").read_text())
    assert res["reference_vs_peer_km"]["max"] == pytest.approx(0.25, abs=1e-9)
    assert res["fast_vs_reference_km"]["60"]["max"] < 1e-4
    assert res["fast_vs_peer_km"]["600"]["max"] == pytest.approx(0.25, abs=1e-4)
    assert (out / "accuracy.png").stat().st_size > 10000
    assert plant_accuracy.main(["--days", "1", "--periods", "7", "--out", str(out)]) == 2  # 7 s does not divide 3600
    assert plant_accuracy.main(["--days", "1", "--peer", str(tmp_path / "missing.csv"), "--out", str(out)]) == 2
