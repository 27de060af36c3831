"""Accuracy of the SIL plant: free drift from the station under every force, the compiled plant at
several control periods against the reference mode, the analytic ephemeris against DE421, and
(optionally) an external propagator's trajectory.

    python -m tools.plant_accuracy [--days 30] [--periods 10,60,600] [--peer peer.csv] [--out DIR]

The peer file is a CSV with a header holding t_s and x_g_km, y_g_km, z_g_km: positions in the
plant's Greenwich frame (docs/sil.md, "The plant": r_G = R3(theta0 + eps t) P0 r_ICRF) from the
same initial state (the station at 45 deg E, at rest in that frame, epoch 2026-03-20T00:00Z).
Writes accuracy.json (every figure below, km) and accuracy.png; prints a table.
Exit status: 0 done, 2 bad input.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from gsscommon.progress import progress
from sil.plant import ForceConfig, Plant

EPOCH = datetime(2026, 3, 20, tzinfo=UTC)
LAMBDA_DEG = 45.0
SAMPLE_S = 3600.0


def drift(plant: Plant, period: float, days: float, label: str, quiet: bool):
    """Zero-thrust positions sampled every SAMPLE_S (a multiple of every period used) and wall s."""
    n = int(round(days * 86400.0 / period))
    every = int(round(SAMPLE_S / period))
    r, v = plant.r_station.copy(), np.zeros(3)
    out = [r.copy()]
    u = np.zeros(3)
    wall0 = time.perf_counter()
    for k in range(n):
        r, v = plant.step(k * period, r, v, u, period)
        if (k + 1) % every == 0:
            out.append(r.copy())
        if not quiet and (k + 1) % max(n // 100, 1) == 0:
            progress(label, k + 1, n)
    return np.array(out), time.perf_counter() - wall0


def read_peer(path: Path, days: float) -> tuple[np.ndarray, np.ndarray]:
    data = np.genfromtxt(path, delimiter=",", names=True)
    for col in ("t_s", "x_g_km", "y_g_km", "z_g_km"):
        if col not in data.dtype.names:
            raise ValueError(f"--peer: {path} has no column {col!r}")
    keep = data["t_s"] <= days * 86400.0 + 1e-6
    t = data["t_s"][keep]
    if not np.allclose(t % SAMPLE_S, 0.0) and not np.allclose(t % SAMPLE_S, SAMPLE_S):
        raise ValueError(f"--peer: samples must be at multiples of {SAMPLE_S:g} s")
    return t, np.column_stack([data["x_g_km"][keep], data["y_g_km"][keep], data["z_g_km"][keep]])


FORCES_ALL = dict(gravity_degree=4, gravity_order=4, sun=True, moon=True, srp=True)


def parse_args(argv):
    parser = argparse.ArgumentParser(prog="python -m tools.plant_accuracy", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--days", type=float, default=30.0, help="free-drift span, days [30]")
    parser.add_argument("--periods", default="10,60,600",
                        help="control periods of the compiled plant, s, comma-separated; each divides 3600 [10,60,600]")
    parser.add_argument("--reference-period", type=float, default=600.0,
                        help="period of the reference run, s (its accuracy does not depend on it) [600]")
    parser.add_argument("--peer", help="an external propagator's trajectory (CSV, see above)")
    parser.add_argument("--out", default="build/report/plant", help="output directory [build/report/plant]")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    return parser.parse_args(argv)


def check_args(args) -> list[float]:
    """The periods; ValueError names the bad flag."""
    if not 0 < args.days <= 366:
        raise ValueError(f"--days: in (0, 366], got {args.days!r}")
    periods = [float(x) for x in args.periods.split(",") if x.strip()]
    if not periods:
        raise ValueError("--periods: at least one period")
    for p in periods + [args.reference_period]:
        if not p > 0 or abs(SAMPLE_S / p - round(SAMPLE_S / p)) > 1e-9:
            raise ValueError(f"--periods/--reference-period: {p!r} s does not divide {SAMPLE_S:g} s")
    if args.days * 86400.0 < SAMPLE_S:
        raise ValueError(f"--days: at least {SAMPLE_S / 86400.0:g} (one sample)")
    return periods


def ephemeris_figures(args, periods, ref, result: dict, curves: dict) -> None:
    """The analytic Sun and Moon against DE421: in position over the drift, and as an
    acceleration at the reference's hourly states (what an onboard model built on the series
    would not know)."""
    analytic_plant = Plant(ForceConfig(**FORCES_ALL, ephemeris="analytic"), EPOCH, LAMBDA_DEG)
    analytic, _ = drift(analytic_plant, periods[0], args.days, "analytic ephemeris", args.quiet)
    d = np.linalg.norm(analytic - ref, axis=1)
    curves["analytic Sun/Moon vs DE421"] = d
    result["analytic_ephemeris_vs_de421_km"] = {"max": float(d.max()), "final": float(d[-1])}
    de421_plant = Plant(ForceConfig(**FORCES_ALL), EPOCH, LAMBDA_DEG)
    zero = np.zeros(3)
    da = [np.linalg.norm(analytic_plant.accel(k * SAMPLE_S, r, zero, zero) - de421_plant.accel(k * SAMPLE_S, r, zero, zero))
          for k, r in enumerate(ref)]
    result["analytic_ephemeris_accel_error_kmps2"] = {"max": float(np.max(da)), "rms": float(np.sqrt(np.mean(np.square(da))))}


def peer_figures(args, peer, ref, fast_runs: dict, result: dict, curves: dict) -> None:
    """The reference and each fast run against the external propagator's samples."""
    t_p, x_p = peer
    idx = np.round(t_p / SAMPLE_S).astype(int)
    ok = idx < len(ref)
    d = np.linalg.norm(ref[idx[ok]] - x_p[ok], axis=1)
    curves["reference vs peer"] = d
    result["reference_vs_peer_km"] = {"max": float(d.max()), "final": float(d[-1]),
                                      "final_t_s": float(t_p[ok][-1]), "file": str(args.peer)}
    result["fast_vs_peer_km"] = {}
    for p, fast in fast_runs.items():
        d = np.linalg.norm(fast[idx[ok]] - x_p[ok], axis=1)
        curves[f"fast T = {p:g} s vs peer"] = d
        result["fast_vs_peer_km"][f"{p:g}"] = {"max": float(d.max()), "final": float(d[-1])}


def plot_accuracy(out: Path, t_h, curves: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.5))
    for label, d in curves.items():
        ax.semilogy(t_h[: len(d)] / 86400.0, np.maximum(d, 1e-9), label=label, ls="--" if "peer" in label else "-")
    ax.axhline(0.5, color="k", ls=":", label="0.5 km (the plant's allowance at 30 days)")
    ax.set_xlabel("days of free drift from 45 deg E")
    ax.set_ylabel("position difference, km")
    ax.set_title("SIL plant accuracy (every force at every stage)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "accuracy.png", dpi=120)
    plt.close(fig)


def print_result(args, result: dict, out: Path) -> None:
    print(f"plant accuracy over {args.days:g} days of free drift (km; max / final):")
    for key, val in result["fast_vs_reference_km"].items():
        thr = result["fast_throughput_sim_s_per_wall_s"][key]
        print(f"  fast T = {key:>4} s vs reference   {val['max']:.3e} / {val['final']:.3e}   ({thr:,.0f}x real time)")
    a = result["analytic_ephemeris_vs_de421_km"]
    print(f"  analytic Sun/Moon vs DE421    {a['max']:.3e} / {a['final']:.3e}   (acceleration: max "
          f"{result['analytic_ephemeris_accel_error_kmps2']['max']:.2e}, rms "
          f"{result['analytic_ephemeris_accel_error_kmps2']['rms']:.2e} km/s^2)")
    if "reference_vs_peer_km" in result:
        p = result["reference_vs_peer_km"]
        print(f"  reference vs peer             {p['max']:.3e} / {p['final']:.3e}")
        for key, val in result["fast_vs_peer_km"].items():
            print(f"  fast T = {key:>4} s vs peer        {val['max']:.3e} / {val['final']:.3e}")
    print(f"-> {out / 'accuracy.json'}, {out / 'accuracy.png'}")


def main(argv=None) -> int:
    args = parse_args(argv)
    try:
        periods = check_args(args)
        peer = read_peer(Path(args.peer), args.days) if args.peer else None
    except (ValueError, OSError) as exc:
        print(f"plant_accuracy: {exc}", file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    ref, ref_wall = drift(Plant(ForceConfig(**FORCES_ALL), EPOCH, LAMBDA_DEG, mode="reference"),
                          args.reference_period, args.days, "reference", args.quiet)
    t_h = np.arange(len(ref)) * SAMPLE_S
    result = {"days": args.days, "epoch": EPOCH.isoformat(), "lambda_deg": LAMBDA_DEG,
              "reference": {"mode": "reference", "period_s": args.reference_period, "wall_s": ref_wall,
                            "drift_from_station_km": float(np.linalg.norm(ref[-1] - ref[0]))},
              "fast_vs_reference_km": {}, "fast_throughput_sim_s_per_wall_s": {}}
    curves = {}
    fast_runs = {}
    for p in periods:
        fast, wall = drift(Plant(ForceConfig(**FORCES_ALL), EPOCH, LAMBDA_DEG), p, args.days, f"fast T={p:g}",
                           args.quiet)
        fast_runs[p] = fast
        d = np.linalg.norm(fast - ref, axis=1)
        curves[f"fast T = {p:g} s vs reference"] = d
        result["fast_vs_reference_km"][f"{p:g}"] = {"max": float(d.max()), "final": float(d[-1])}
        result["fast_throughput_sim_s_per_wall_s"][f"{p:g}"] = args.days * 86400.0 / wall
    ephemeris_figures(args, periods, ref, result, curves)
    if peer is not None:
        peer_figures(args, peer, ref, fast_runs, result, curves)
    (out / "accuracy.json").write_text(json.dumps(result, indent=2) + "\n")
    plot_accuracy(out, t_h, curves)
    print_result(args, result, out)
    return 0


if __name__ == "__main__":
    from gsscommon.cli import guarded

    sys.exit(guarded("python -m tools.plant_accuracy", main))
