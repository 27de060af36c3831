"""The self-check's table: station_keeping_1y's configuration with a truth the flight software is not
told, one SIL run per row (docs/guarantee.md, "Measured").

    python -m tools.truth_table [--days 5] [--out build/report/truth] [--json]
    make truth-table [DAYS=5]

Each row is one `python -m sil.run` of sil/scenarios/station_keeping_1y.toml with a [truth] table
(exact fixes unless the row says otherwise; the flight is told what the base scenario says). The
runs' folders, table.md and table.json go to --out. About a minute per row for 5 days.
Exit status: 0; 1 when a run failed (a recorded error) or a row's expectation did not hold (the
rows without navigation errors beyond the told bound must have 0 steps outside a guaranteed set,
the bias row some); 2 for bad input.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

from gsscommon.progress import progress

ROOT = Path(__file__).resolve().parents[1]
BASE = ROOT / "sil" / "scenarios" / "station_keeping_1y.toml"
# (label, [truth] body, the figure before the self-check (60 days) or "", may miss the truth)
ROWS = [
    ("none (the truth is what the flight is told)", "", "0", False),
    ("an extra 3e-10 km/s^2 along-track (2 q: a leak)", "extra_accel_rtn_kmps2 = [0.0, 3e-10, 0.0]", "17,563", False),
    ("the same at 1e-9 km/s^2", "extra_accel_rtn_kmps2 = [0.0, 1e-9, 0.0]", "86,371", False),
    ("thrust executed 1 % strong", "thrust_scale = 1.01", "2,813", False),
    ("thrust 3 % strong", "thrust_scale = 1.03", "6,341", False),
    ("thrust turned 1 deg", "thrust_pointing_deg = 1.0", "4,399", False),
    ("a random-walk acceleration, 1e-12 km/s^2/sqrt(s)", "random_walk_kmps2_per_sqrt_s = 1e-12", "", False),
    ("a 1 cm/s along-track impulse at 12 h (a momentum dump)",
     "impulse_t_s = [43200.0]\nimpulse_dv_rtn_kmps = [[0.0, 1e-5, 0.0]]", "", False),
    ("the plant's C_R 1.8, the flight told 1.3", "cr = 1.8", "", False),
    ("navigation biased 20 m along-track, told 1 m (unseen)",
     "[truth.navigation]\nbias_pos_km = [0.0, 0.02, 0.0]", "", True),
]
NAV_TOLD = "\n[navigation]\npos_err_km = 0.001\nvel_err_kmps = 1e-6\n"


def scenario_text(truth: str, bias: bool) -> str:
    text = BASE.read_text() + (NAV_TOLD if bias else "")
    return text + ("\n[truth]\n" + truth + "\n" if truth else "")


def run_row(k: int, truth: str, bias: bool, days: float, out: Path) -> dict:
    path = out / f"row{k}.toml"
    path.write_text(scenario_text(truth, bias))
    proc = subprocess.run([sys.executable, "-m", "sil.run", "--scenario", str(path), "--duration-days", repr(days),
                           "--out", str(out / f"row{k}"), "--quiet"], cwd=ROOT, capture_output=True, text=True)
    summary = out / f"row{k}" / "summary.json"
    if not summary.exists():
        return {"exit_status": proc.returncode, "error": proc.stderr.strip()[-500:]}
    s = json.loads(summary.read_text())
    c = s.get("node_counters") or {}
    return {"exit_status": proc.returncode, "steps": s["steps"], "guaranteed_steps": s["guaranteed_steps"],
            "steps_outside_guaranteed_set": s["steps_outside_guaranteed_set"],
            "inconsistent_fixes": c.get("inconsistent_fixes"), "q_raises": c.get("q_raises"),
            "q_lowers": c.get("q_lowers"), "max_q_used_kmps2": s["self_check"]["max_q_used_kmps2"],
            "ceiling_steps": s["self_check"]["ceiling_steps"], "max_f_kmps2": s["max_f_kmps2"],
            "errors": s["errors"]}


def table(rows: list[dict], days: float) -> str:
    lines = [f"| what the truth did differently | steps outside a guaranteed set ({days:g} days; before, 60 days) "
             "| inconsistent fixes | q raised / lowered (largest q_used, km/s^2) | guaranteed steps | largest residual |f|, km/s^2 |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        if "error" in r:
            lines.append(f"| {r['label']} | run failed: {r['error']} | | | | |")
            continue
        before = f" ({r['before']})" if r["before"] else ""
        lines.append(f"| {r['label']} | {r['steps_outside_guaranteed_set']:,}{before} | {r['inconsistent_fixes']:,} | "
                     f"{r['q_raises']} / {r['q_lowers']} ({r['max_q_used_kmps2']:.3g}) | "
                     f"{r['guaranteed_steps']:,} of {r['steps']:,} | {r['max_f_kmps2']:.3g} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools.truth_table", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--days", type=float, default=5.0, help="days per run [5]")
    ap.add_argument("--out", default=str(ROOT / "build" / "report" / "truth"), help="output folder")
    ap.add_argument("--json", action="store_true", help="print the rows as JSON")
    args = ap.parse_args(argv)
    if not 0.01 <= args.days <= 366:
        print(f"truth_table: --days: within [0.01, 366], got {args.days!r}", file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows, bad = [], 0
    for k, (label, truth, before, may_miss) in enumerate(ROWS):
        progress("truth table", k, len(ROWS))
        r = {"label": label, "truth": truth, "before": before, **run_row(k, truth, may_miss, args.days, out)}
        ok = "error" not in r and not r["errors"] and \
            ((r["steps_outside_guaranteed_set"] > 0) if may_miss else (r["steps_outside_guaranteed_set"] == 0))
        bad += not ok
        rows.append(r)
    progress("truth table", len(ROWS), len(ROWS))
    text = table(rows, args.days)
    (out / "table.md").write_text(text)
    (out / "table.json").write_text(json.dumps(rows, indent=1))
    print(json.dumps(rows, indent=1) if args.json else text)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
