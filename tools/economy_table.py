"""The box law's table: a year of station_keeping_1y at three stations and three alphas, and the
paper's law on the same year for comparison (docs/economy.md, README).

    python -m tools.economy_table [--days 365] [--out build/report/economy] [--json]
    make economy [DAYS=365]

Each row is one SIL run (`python -m sil.run`, its own network namespace) of
sil/scenarios/station_keeping_1y.toml with `lambda_deg` or `alpha` changed, plus the paper's law
(`law = "paper"`, the paper's gains, q = 2e-8) at 45 deg E with the same forces and thrust limit.
The runs' folders, `table.md` and `table.json` go to --out. About 2 minutes per run for a year.
Exit status: 0; 1 when a run fails; 2 for bad input.
"""
from __future__ import annotations

import argparse
import json
import math
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BASE = ROOT / "sil" / "scenarios" / "station_keeping_1y.toml"
ROWS = [("45 deg E", 45.0, 1.0, "box"), ("75 deg E (near a stable point)", 75.0, 1.0, "box"),
        ("15 deg W (near the unstable point at 11.5 deg W)", -15.0, 1.0, "box"),
        ("117 deg E (the largest longitude acceleration)", 117.0, 1.0, "box"),
        ("45 deg E, alpha = 0.8", 45.0, 0.8, "box"), ("45 deg E, alpha = 1.2", 45.0, 1.2, "box"),
        ("45 deg E, the paper's law", 45.0, 1.0, "paper")]


def scenario_text(lambda_deg: float, alpha: float, law: str) -> str:
    text = BASE.read_text()
    text = text.replace("[control]\n", f"[control]\nlambda_deg = {lambda_deg!r}\nalpha = {alpha!r}\n", 1)
    if law == "paper":
        text = re.sub(r'^law = "box"$', 'law = "paper"', text, flags=re.M)
        text = re.sub(r"^q_kmps2 = .*$", "q_kmps2 = 2e-8", text, flags=re.M)
        text = re.sub(r"^box_l(on|at)_deg = .*\n", "", text, flags=re.M)
        text = re.sub(r"^\[flight\]\n(max_dev_\w+ = .*\n)+", "", text, flags=re.M)
    return text


def run_row(out: Path, name: str, lambda_deg: float, alpha: float, law: str, days: float) -> dict:
    slug = re.sub(r"[^a-z0-9]+", "_", name.lower()).strip("_")
    toml = out / f"{slug}.toml"
    toml.write_text(scenario_text(lambda_deg, alpha, law))
    run = out / slug
    proc = subprocess.run([sys.executable, "-m", "sil.run", "--scenario", str(toml), "--out", str(run), "--quiet",
                           "--duration-days", repr(days)], cwd=ROOT, capture_output=True, text=True,
                          timeout=3600)
    if proc.returncode != 0:
        raise RuntimeError(f"{name}: sil.run exited {proc.returncode}: {proc.stderr[-1500:]}")
    s = json.loads((run / "summary.json").read_text())
    if law == "paper":
        from sil.scenario import load
        from sil.sk_minimum import minimum
        sc = load(toml)
        mini = minimum(lambda_deg, sc.epoch, max(days, 1.0))["delta_v_min_mps_per_year"]
        s["delta_v_min_mps_per_year"] = mini
        s["delta_v_ratio"] = s["delta_v_mps_per_year"] / mini
        box = s["guaranteed_box"]
        s["guaranteed_box_deg"] = {"longitude": box["longitude"], "latitude": box["latitude"]}
    return {"row": name, "lambda_deg": lambda_deg, "alpha": alpha, "law": law, "days": days,
            **{k: s.get(k) for k in ("delta_v_mps_per_year", "delta_v_min_mps_per_year", "delta_v_ratio",
                                     "max_longitude_error_deg", "max_latitude_error_deg", "guaranteed_box_deg",
                                     "outside_onboard_ellipsoid", "steps_with_f_above_bound", "saturated_steps",
                                     "guaranteed_steps", "steps", "wall_s")}}


def table_md(rows: list[dict]) -> str:
    lines = ["| run | ΔV (m/s per year) | minimum | ratio | max \\|lon\\| / \\|lat\\| (deg) | guaranteed box (deg) | "
             "outside the set / above q / saturated steps |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        g = r["guaranteed_box_deg"] or {}
        lines.append(f"| {r['row']} | {r['delta_v_mps_per_year']:.2f} | {r['delta_v_min_mps_per_year']:.2f} | "
                     f"{r['delta_v_ratio']:.3f} | {r['max_longitude_error_deg']:.4f} / "
                     f"{r['max_latitude_error_deg']:.4f} | {g.get('longitude', math.nan):.4f} x "
                     f"{g.get('latitude', math.nan):.4f} | {r['outside_onboard_ellipsoid']} / "
                     f"{r['steps_with_f_above_bound']} / {r['saturated_steps']} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tools.economy_table", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--days", type=float, default=365.0, help="simulated days per run [365]")
    parser.add_argument("--out", default=str(ROOT / "build" / "report" / "economy"), help="output folder")
    parser.add_argument("--json", action="store_true", help="print the rows as JSON")
    args = parser.parse_args(argv)
    if not (math.isfinite(args.days) and 0.5 <= args.days <= 366.0):
        print(f"economy_table: --days: in [0.5, 366], got {args.days!r}", file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    try:
        for i, (name, lam, alpha, law) in enumerate(ROWS):
            print(f"economy_table: [{i + 1}/{len(ROWS)}] {name} ...", file=sys.stderr, flush=True)
            rows.append(run_row(out, name, lam, alpha, law, args.days))
    except RuntimeError as exc:
        print(f"economy_table: {exc}", file=sys.stderr)
        return 1
    (out / "table.json").write_text(json.dumps(rows, indent=1))
    (out / "table.md").write_text(table_md(rows))
    print(json.dumps(rows, indent=1) if args.json else table_md(rows), end="")
    return 0


if __name__ == "__main__":
    from gsscommon.cli import guarded

    sys.exit(guarded("python -m tools.economy_table", main))
