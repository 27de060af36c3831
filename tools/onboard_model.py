"""The onboard model's error against the plant: the residual bound q_res of the box law.

    python -m tools.onboard_model [--lambda-deg 45] [--epoch 2026-03-20T00:00:00Z] [--days 365.25]
                                  [--step-s 60] [--box-deg 0.05] [--margin 3] [--json]

The box law (docs/economy.md) predicts the perturbations with the onboard model
(fsw/src/gss_orbit.c: EGM96 4x4, the analytic Sun and Moon, SRP with the conical shadow) and
guarantees its bound for a residual |f - f_model| <= q. This tool measures that residual where
the satellite can be: at the station, at the four corners of the box (longitude and latitude
+-box), 10 km above and below the station, and at the station moving at 2 m/s along each
axis, every --step-s over --days, against the plant with every force (DE421 Sun and Moon).
The step must resolve the eclipses: the analytic Sun is ~0.1 deg off, which moves the shadow's
edge by ~20 s, and the largest error (5.2e-11 km/s^2 at 45 deg E in 2026) is in a penumbra of
the autumn eclipse season; a 1-hour step misses it (3.6e-11). Both sides give
the total acceleration in the Greenwich frame with the same central term and frame terms, so
their difference is the model's error. It prints the largest and the rms error and
q_res = margin x largest (the scenario's q_kmps2). Exit status: 0, or 2 for bad input.
"""
from __future__ import annotations

import argparse
import itertools
import json
import math
import sys
from datetime import datetime

import numpy as np

from gsscommon.cli import add_station_args, station_epoch
from gsscommon.progress import progress
from sil.onboard import OnboardModel
from sil.plant import ForceConfig, Plant

RADIAL_KM = 10.0
SPEED_KMPS = 2e-3


def sample_points(r_s: float, lambda_deg: float, box_deg: float):
    """The station, the box's corners, above and below, moving: (position, velocity) pairs."""
    def at(dlon, dlat, dr):
        lon, lat, rad = math.radians(lambda_deg + dlon), math.radians(dlat), r_s + dr
        return rad * np.array([math.cos(lat) * math.cos(lon), math.cos(lat) * math.sin(lon), math.sin(lat)])
    zero = np.zeros(3)
    pts = [(at(0.0, 0.0, 0.0), zero)]
    pts += [(at(a * box_deg, b * box_deg, 0.0), zero) for a, b in itertools.product((-1.0, 1.0), (-1.0, 1.0))]
    pts += [(at(0.0, 0.0, dr), zero) for dr in (-RADIAL_KM, RADIAL_KM)]
    pts += [(pts[0][0], SPEED_KMPS * np.eye(3)[axis]) for axis in range(3)]
    return pts


def measure(lambda_deg: float, epoch: datetime, days: float, step_s: float, box_deg: float,
            cr: float = 1.3, area_to_mass_m2pkg: float = 0.02) -> dict:
    forces = ForceConfig(gravity_degree=4, gravity_order=4, sun=True, moon=True, srp=True, cr=cr,
                         area_to_mass_m2pkg=area_to_mass_m2pkg, ephemeris="de421")
    plant = Plant(forces, epoch, lambda_deg)
    model = OnboardModel(epoch, cr=cr, area_to_mass_m2pkg=area_to_mass_m2pkg)
    pts = sample_points(float(np.linalg.norm(plant.r_station)), lambda_deg, box_deg)
    zero = np.zeros(3)
    n = int(days * 86400.0 / step_s)
    errs = np.empty((n + 1, len(pts)))
    every = max((n + 1) // 200, 1)
    for k in range(n + 1):
        if k % every == 0 or k == n:
            progress("onboard_model", k + 1, n + 1)
        t = k * step_s
        for j, (r, v) in enumerate(pts):
            errs[k, j] = np.linalg.norm(plant.accel(t, r, v, zero) - model.accel(t, r, v))
    worst = np.unravel_index(np.argmax(errs), errs.shape)
    return {"lambda_deg": lambda_deg, "epoch": epoch.isoformat(), "days": days, "step_s": step_s,
            "box_deg": box_deg, "points": len(pts),
            "max_error_kmps2": float(errs.max()), "rms_error_kmps2": float(np.sqrt(np.mean(errs**2))),
            "max_error_day": float(worst[0] * step_s / 86400.0),
            "method": "|plant (DE421, every force) - onboard model| at the station and the box corners "
                      "(tools/onboard_model.py)"}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tools.onboard_model", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    add_station_args(parser)
    parser.add_argument("--step-s", type=float, default=60.0, help="sampling step, s [60]")
    parser.add_argument("--box-deg", type=float, default=0.05, help="box half-width, deg [0.05]")
    parser.add_argument("--margin", type=float, default=3.0, help="q_res = margin x the largest error [3]")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    args = parser.parse_args(argv)
    epoch = station_epoch("onboard_model", args)
    if epoch is None:
        return 2
    for name, val, ok in (("--days", args.days, 0.0 < args.days <= 3660.0),
                          ("--step-s", args.step_s, 1.0 <= args.step_s <= 86400.0),
                          ("--box-deg", args.box_deg, 0.0 <= args.box_deg <= 1.0),
                          ("--margin", args.margin, 1.0 <= args.margin <= 100.0)):
        if not (ok and math.isfinite(val)):
            print(f"onboard_model: {name}: out of range, got {val!r}", file=sys.stderr)
            return 2
    res = measure(args.lambda_deg, epoch, args.days, args.step_s, args.box_deg)
    res["margin"] = args.margin
    res["q_res_kmps2"] = args.margin * res["max_error_kmps2"]
    if args.json:
        print(json.dumps(res, indent=2))
    else:
        print(f"onboard model vs plant at {args.lambda_deg:g} deg E from {epoch.isoformat()} over {args.days:g} days "
              f"({res['points']} points, every {args.step_s:g} s):")
        print(f"  largest error {res['max_error_kmps2']:.3e} km/s^2 (day {res['max_error_day']:.1f}), "
              f"rms {res['rms_error_kmps2']:.3e}")
        print(f"  q_res = {args.margin:g} x largest = {res['q_res_kmps2']:.3e} km/s^2")
    return 0


if __name__ == "__main__":
    from gsscommon.cli import guarded

    sys.exit(guarded("python -m tools.onboard_model", main))
