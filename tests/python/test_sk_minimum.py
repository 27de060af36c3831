"""sil/sk_minimum.py: the station-keeping Delta-V minimum from the plant's forces, against a
closed form (the 2,2 tesseral's longitude acceleration) and against the plant's own free drift
(the inclination vector's change over a year)."""
from __future__ import annotations

import json
import math
from datetime import UTC, datetime

import numpy as np
import pytest

from gsscommon.model import R_S_KM, RATE_RADPS
from sil import forces, sk_minimum
from sil.plant import ForceConfig, Plant

EPOCH = datetime(2026, 3, 20, tzinfo=UTC)


@pytest.mark.parametrize("lambda_deg", [45.0, -15.0, 105.0])
def test_longitude_acceleration_of_the_2_2_term_matches_the_closed_form(lambda_deg):
    """With gravity to degree and order 2 only (no third bodies, no SRP) the mean along-track
    acceleration at the station is the J22 term's, whose longitude acceleration is
    lambda'' = 18 eps^2 (R/r)^2 J22 sin(2 (lambda - lambda22)) (J22, lambda22 from C22, S22,
    unnormalized). Exact at the equator; 1e-6 relative covers rounding and r_S's model mu."""
    res = sk_minimum.minimum(lambda_deg, EPOCH, 10.0, forces=ForceConfig(gravity_degree=2, gravity_order=2))
    c, s = forces.unnormalized(2, 2)
    j22 = math.hypot(c[2, 2], s[2, 2])
    lam22 = 0.5 * math.atan2(s[2, 2], c[2, 2])
    expect = 18.0 * RATE_RADPS**2 * (forces.R_EGM96_KM / R_S_KM) ** 2 * j22 * math.sin(2.0 * (math.radians(lambda_deg) - lam22))
    got = math.radians(res["longitude_acceleration_deg_per_day2"]) / 86400.0**2
    assert got == pytest.approx(expect, rel=1e-6)
    # The field's only normal force at the equator is C21/S21's (~1e-14 km/s^2), fixed in the
    # rotating frame: it averages out over each day, leaving micrometres per second.
    assert res["north_south_mps_per_year"] < 1e-4


def test_inclination_change_matches_the_plants_free_drift():
    """The year's north-south minimum from the forcing integral at the station against the
    inclination vector of the plant's own free drift from the station over the same year (daily
    means at both ends, in the plant's inertial frame). The drifting satellite leaves the station
    by a few degrees of longitude, which the lunisolar forcing hardly notices; 2 % covers that
    and the J2 nodal regression acting on the growing vector."""
    days = 365.25
    res = sk_minimum.minimum(45.0, EPOCH, days)
    plant = Plant(ForceConfig(gravity_degree=4, gravity_order=4, sun=True, moon=True, srp=True), EPOCH, 45.0)
    period = 3600.0
    r, v = plant.r_station.copy(), np.zeros(3)
    q = []
    w = np.array([0.0, 0.0, RATE_RADPS])
    for k in range(int(round(days * 86400.0 / period)) + 1):
        t = k * period
        th = plant.frame.theta(t)
        c, s_ = math.cos(th), math.sin(th)
        to_inertial = np.array([[c, -s_, 0.0], [s_, c, 0.0], [0.0, 0.0, 1.0]])  # R3(theta)^T
        h = np.cross(to_inertial @ r, to_inertial @ (v + np.cross(w, r)))
        q.append(h[:2] / np.linalg.norm(h))
        r, v = plant.step(t, r, v, np.zeros(3), period)
    q = np.array(q)
    start, end = q[:24].mean(axis=0), q[-24:].mean(axis=0)
    drift_deg = math.degrees(math.asin(np.linalg.norm(end - start)))
    assert res["inclination_change_deg"] == pytest.approx(drift_deg, rel=0.02)
    assert 0.8 < drift_deg < 1.1  # the lunisolar drift of these years (the Moon's node near its maximum)


def test_the_minimum_adds_up_and_the_cli_reports_it(capsys):
    assert sk_minimum.main(["--days", "30", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["delta_v_min_mps"] == pytest.approx(
        (res["north_south_mps_per_year"] + res["east_west_mps_per_year"]) * 30.0 / 365.25, rel=1e-12)
    v = R_S_KM * RATE_RADPS * 1e3
    assert res["north_south_mps_per_year"] * 30.0 / 365.25 == pytest.approx(
        v * math.radians(res["inclination_change_deg"]), rel=1e-9)
    for bad in (["--days", "0.5"], ["--lambda-deg", "400"], ["--epoch", "yesterday"], ["--cr", "-1"]):
        assert sk_minimum.main(bad) == 2
