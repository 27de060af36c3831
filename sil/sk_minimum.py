"""The physical minimum station-keeping Delta-V at a station, from the SIL plant's own forces.

    python -m sil.sk_minimum [--lambda-deg 45] [--epoch 2026-03-20T00:00:00Z] [--days 365.25]
                               [--cr 1.3] [--area-to-mass 0.02] [--json]

Method (docs/sil.md, "Station-keeping Delta-V minimum"). A satellite kept at the station feels
the plant's true acceleration a(t) at the station point (at rest in the Greenwich frame: EGM96
4x4, Sun and Moon from DE421, SRP with shadow; the central term and the frame terms are the
orbit itself). Split a into radial a_R, along-track a_T (east) and normal a_N (north), with u(t)
the station's right ascension. For a near-circular, near-equatorial orbit of speed V:

* longitude: the drift rate changes as d(lambda_dot)/dt = -3 a_T / r, so holding the mean
  longitude costs |integral of a_T dt| (tangential burns are efficient at any time);
* inclination: the orbit normal changes as d(h_x, h_y)/dt = r a_N (sin u, -cos u), i.e. the
  inclination vector as (1/V) a_N (sin u, -cos u); holding it costs
  |integral of a_N (sin u, -cos u) dt| (burns at the nodes, the impulsive optimum);
* eccentricity: SRP and the Sun drive a yearly eccentricity circle that a box of +-0.05 deg
  contains (reported, not charged: 2 e in longitude).

The integrals use the trapezoidal rule (numpy, scipy) on a 600 s grid (the integrands are smooth and periodic
within a day: the error is far below the forces' own). The sum is the minimum for holding the
station with ideal impulsive control; a real law pays more (thrust limits, firing arcs).
Exit status: 0, or 2 for bad input.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from datetime import datetime

import numpy as np
from scipy.integrate import cumulative_trapezoid

from gsscommon.cli import add_station_args, station_epoch
from gsscommon.model import R_S_KM, RATE_RADPS
from sil.plant import ForceConfig, Plant

STEP_S = 600.0


def _directions(lambda_deg: float):
    lam = math.radians(lambda_deg)
    radial = np.array([math.cos(lam), math.sin(lam), 0.0])
    east = np.array([-math.sin(lam), math.cos(lam), 0.0])
    return radial, east, np.array([0.0, 0.0, 1.0])


def minimum(lambda_deg: float, epoch: datetime, days: float, cr: float = 1.3,
            area_to_mass_m2pkg: float = 0.02, ephemeris: str = "de421", forces: ForceConfig | None = None) -> dict:
    """The minimum Delta-V over `days` at the station and what it is made of (SI units).
    forces: another force model than every force (the tests take some away)."""
    if forces is None:
        forces = ForceConfig(gravity_degree=4, gravity_order=4, sun=True, moon=True, srp=True, cr=cr,
                             area_to_mass_m2pkg=area_to_mass_m2pkg, ephemeris=ephemeris)
    plant = Plant(forces, epoch, lambda_deg)
    r_s = plant.r_station
    radial, east, north = _directions(lambda_deg)
    n = int(round(days * 86400.0 / STEP_S))
    t = np.arange(n + 1) * STEP_S
    zero = np.zeros(3)
    # The orbit's own acceleration at the station (central field, frame terms) is removed: at rest
    # at r_s in the rotating frame it is -mu r/|r|^3 + eps^2 r (not zero: r_s is the central
    # field's equilibrium for the model's mu, not the plant's); what is left are the perturbations.
    central = -plant.gravity.gm * r_s / np.linalg.norm(r_s) ** 3 + RATE_RADPS**2 * np.array([r_s[0], r_s[1], 0.0])
    acc = np.array([plant.accel(tk, r_s, zero, zero) for tk in t]) - central
    a_r, a_t, a_n = acc @ radial, acc @ east, acc @ north
    u = plant.frame.theta(t) + math.radians(lambda_deg)  # the station's right ascension
    ew_kmps = abs(float(np.trapezoid(a_t, dx=STEP_S)))
    ns_vec = np.trapezoid(np.column_stack([a_n * np.sin(u), -a_n * np.cos(u)]), dx=STEP_S, axis=0)
    ns_kmps = float(np.linalg.norm(ns_vec))
    # Eccentricity forcing (Gauss, near-circular): de/dt = (a_R (sin u, -cos u) + 2 a_T (cos u, sin u)) / V;
    # its path over the span and the radius of the circle it draws about its mean (a law that keeps
    # it centred leaves a daily longitude libration of +-2 e)
    v_kmps = R_S_KM * RATE_RADPS
    de_dt = np.column_stack([a_r * np.sin(u) + 2.0 * a_t * np.cos(u), -a_r * np.cos(u) + 2.0 * a_t * np.sin(u)]) / v_kmps
    de = cumulative_trapezoid(de_dt, dx=STEP_S, axis=0, initial=0.0)
    e_radius = float(np.max(np.linalg.norm(de - de.mean(axis=0), axis=1)))
    years = days / 365.25
    seconds = days * 86400.0
    lam_ddot = -3.0 * float(np.trapezoid(a_t, dx=STEP_S)) / seconds / R_S_KM  # rad/s^2, mean over the span
    return {
        "lambda_deg": lambda_deg, "epoch": epoch.isoformat(), "days": days, "ephemeris": ephemeris,
        "cr": cr, "area_to_mass_m2pkg": area_to_mass_m2pkg,
        "delta_v_min_mps": 1e3 * (ew_kmps + ns_kmps),
        "delta_v_min_mps_per_year": 1e3 * (ew_kmps + ns_kmps) / years,
        "east_west_mps_per_year": 1e3 * ew_kmps / years,
        "north_south_mps_per_year": 1e3 * ns_kmps / years,
        "longitude_acceleration_deg_per_day2": math.degrees(lam_ddot) * 86400.0**2,
        "inclination_change_deg": math.degrees(ns_kmps / v_kmps),
        "inclination_change_direction_deg": math.degrees(math.atan2(ns_vec[1], ns_vec[0])),
        "eccentricity_change": float(np.linalg.norm(de[-1])),
        "eccentricity_circle_radius": e_radius,
        "eccentricity_longitude_libration_deg": math.degrees(2.0 * e_radius),
        "method": "integrals of the plant's perturbing acceleration at the station over the span "
                  "(sil/sk_minimum.py; docs/sil.md)",
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m sil.sk_minimum", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    add_station_args(parser)
    parser.add_argument("--cr", type=float, default=1.3, help="SRP coefficient C_R [1.3]")
    parser.add_argument("--area-to-mass", type=float, default=0.02, help="A/m, m^2/kg [0.02]")
    parser.add_argument("--ephemeris", choices=("de421", "analytic"), default="de421", help="Sun and Moon [de421]")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    args = parser.parse_args(argv)
    epoch = station_epoch("sk_minimum", args)
    if epoch is None:
        return 2
    for name, val, ok in (("--days", args.days, 1.0 <= args.days <= 3660.0),
                          ("--cr", args.cr, 0.0 <= args.cr <= 2.0),
                          ("--area-to-mass", args.area_to_mass, 0.0 <= args.area_to_mass <= 1.0)):
        if not ok:
            print(f"sk_minimum: {name}: out of range, got {val!r}", file=sys.stderr)
            return 2
    res = minimum(args.lambda_deg, epoch, args.days, args.cr, args.area_to_mass, args.ephemeris)
    if args.json:
        print(json.dumps(res, indent=2))
    else:
        print(f"station {args.lambda_deg:g} deg E from {epoch.isoformat()} over {args.days:g} days:")
        print(f"  minimum Delta-V {res['delta_v_min_mps_per_year']:.2f} m/s per year = north-south "
              f"{res['north_south_mps_per_year']:.2f} + east-west {res['east_west_mps_per_year']:.2f}")
        print(f"  inclination vector moves {res['inclination_change_deg']:.4f} deg; longitude acceleration "
              f"{res['longitude_acceleration_deg_per_day2']:.3e} deg/day^2")
        print(f"  eccentricity circle radius {res['eccentricity_circle_radius']:.2e} "
              f"(+-{res['eccentricity_longitude_libration_deg']:.3f} deg of daily longitude libration; not charged)")
    return 0


if __name__ == "__main__":
    from gsscommon.cli import guarded

    sys.exit(guarded("python -m sil.sk_minimum", main))
