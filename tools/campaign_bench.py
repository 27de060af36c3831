"""Campaign scaling (make bench): the same 8-run campaign (perturbed_30d, 1 day each) on a local
Dask cluster of 1 and of 2 workers; runs per hour for each, their ratio, and the engine's
overhead per run against a run's sil.run time.

    python -m tools.campaign_bench [--runs N] [--days D]
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def measure(runs: int = 8, days: float = 1.0) -> dict:
    out = {"runs": runs, "days": days}
    with tempfile.TemporaryDirectory(prefix="gss-campaign-bench-") as tmp:
        camp = Path(tmp) / "bench.toml"
        camp.write_text(f'name = "bench"\nbase = "{ROOT}/sil/scenarios/perturbed_30d.toml"\nruns = {runs}\nseed = 5\n'
                        f'duration_days = {days!r}\n[vary."control.alpha"]\ndist = "uniform"\nlow = 0.8\nhigh = 1.2\n')
        for workers in (1, 2):
            folder = Path(tmp) / f"w{workers}"
            proc = subprocess.run([sys.executable, "-m", "sil.campaign", "--quiet", "--campaign", str(camp), "--out",
                                   str(folder), "--workers", str(workers)], cwd=ROOT, capture_output=True, text=True,
                                  timeout=3600)
            if proc.returncode != 0:
                raise RuntimeError(f"campaign with {workers} workers exited {proc.returncode}: {proc.stderr[-800:]}")
            meta = json.loads((folder / "campaign.json").read_text())
            out[f"workers_{workers}"] = {k: meta[k] for k in ("runs_per_hour", "wall_s", "cluster_start_s",
                                                              "engine_overhead_per_run_s", "engine_overhead_fraction")}
    out["scaling_2_over_1"] = out["workers_2"]["runs_per_hour"] / out["workers_1"]["runs_per_hour"]
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools.campaign_bench", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=8, help="runs of the campaign [8]")
    ap.add_argument("--days", type=float, default=1.0, help="simulated days per run [1]")
    args = ap.parse_args(argv)
    if not 2 <= args.runs <= 1000 or not 0 < args.days <= 30:
        print("campaign_bench: --runs in 2..1000, --days in (0, 30]", file=sys.stderr)
        return 2
    print(json.dumps(measure(args.runs, args.days), indent=1))
    return 0


if __name__ == "__main__":
    from gsscommon.cli import guarded

    sys.exit(guarded("python -m tools.campaign_bench", main))
