"""Tightness of every bound method over a grid of configurations, not only the paper's.

Runs gss-design --json for each configuration of a grid (station longitude, alpha, the kinematic
gains scaled together, tau, the control period) and tabulates bound / exact worst case per method
and output group. The ratio does not depend on q (every bound and the exact worst case scale
with it). Geographic outputs here are the linearized ones (the flight adds the nonlinear remainder,
gss_bound_geo_remainder, which is below 1e-4 relative at these box sizes).

    python -m tools.bounds_grid --out build/report/bounds-grid [--quick] [--workers 2]

Writes grid.md (the range table, the command and the grid) and grid.json (every design's ratios).
Designs the flight code rejects (sampled loop not stable at that period) are listed, not hidden.
"""
from __future__ import annotations

import argparse
import concurrent.futures
import itertools
import json
import subprocess
import sys
import time
from pathlib import Path

from gsscommon.model import GSS_DESIGN
from gsscommon.progress import progress

ROOT = Path(__file__).resolve().parents[1]

PAPER_S = (5e-4, 2e-4, 1.5e-4)
GROUPS = {"positions": "position_km", "velocities": "velocity_kmps", "longitude": "longitude_deg",
          "latitude": "latitude_deg", "radius": "radius_km"}
METHODS = ["discrete_default", "discrete_tight", "discrete_scaled_trace", "discrete_paper", "continuous_eq28",
           "lyapunov_improved", "lyapunov_paper"]


def grid(quick: bool = False) -> list[dict]:
    """The paper's point plus a factorial grid around it."""
    if quick:
        return [dict(lambda_deg=45.0, alpha=1.0, s_scale=1.0, tau_s=2500.0, period_s=60.0),
                dict(lambda_deg=-120.0, alpha=0.8, s_scale=3.0, tau_s=1000.0, period_s=60.0)]
    pts = [dict(lambda_deg=45.0, alpha=1.0, s_scale=1.0, tau_s=2500.0, period_s=60.0)]
    for lam, alpha, s_scale, tau, period in itertools.product((-120.0, 45.0, 179.0), (0.8, 1.2), (0.3, 3.0),
                                                              (1000.0, 5000.0), (5.0, 60.0, 1200.0)):
        pts.append(dict(lambda_deg=lam, alpha=alpha, s_scale=s_scale, tau_s=tau, period_s=period))
    return pts


def design_flags(p: dict) -> list[str]:
    s = ",".join(repr(x * p["s_scale"]) for x in PAPER_S)
    return ["--lambda-deg", repr(p["lambda_deg"]), "--alpha", repr(p["alpha"]), "--s", s,
            "--tau-s", repr(p["tau_s"]), "--period-s", repr(p["period_s"])]


def run_one(p: dict) -> dict:
    proc = subprocess.run([str(GSS_DESIGN), "--json", *design_flags(p)], capture_output=True, text=True,
                          timeout=900)
    if proc.returncode != 0:
        return {"point": p, "rejected": proc.stderr.strip().splitlines()[-1] if proc.stderr else proc.returncode}
    d = json.loads(proc.stdout)
    exact = d["bounds"]["exact"]
    ratios = {}
    for m in METHODS:
        blk = d["bounds"]["methods"].get(m)
        if blk is None:
            continue
        ratios[m] = {}
        for g, key in GROUPS.items():
            b, e = blk[key], exact[key]
            if isinstance(b, list):
                ratios[m][g] = [bi / ei for bi, ei in zip(b, e, strict=True)]
            else:
                ratios[m][g] = [b / e]
    return {"point": p, "ratios": ratios}


def summarize(results: list[dict]) -> dict:
    table = {}
    for m in METHODS:
        table[m] = {}
        for g in GROUPS:
            vals = [x for r in results if "ratios" in r and m in r["ratios"] for x in r["ratios"][m][g]]
            if vals:
                table[m][g] = (min(vals), max(vals))
    return table


def fmt(lo: float, hi: float) -> str:
    def one(x):
        return f"{x:.4g}" if x < 100 else f"{x:.3g}"
    return f"{one(lo)} – {one(hi)}"


def by_period_lines(ok: list[dict]) -> list[str]:
    """The largest bound / exact over all outputs of each onboard method, by control period."""
    periods = sorted({r["point"]["period_s"] for r in ok})
    lines = ["", "Largest bound / exact over all outputs, by control period:", "",
             "| method | " + " | ".join(f"T = {p:g} s" for p in periods) + " |",
             "|---|" + "---|" * len(periods)]
    for m in ("discrete_default", "discrete_tight", "discrete_scaled_trace"):
        cells = []
        for p in periods:
            vals = [x for r in ok if r["point"]["period_s"] == p and m in r["ratios"]
                    for g in GROUPS for x in r["ratios"][m][g]]
            cells.append(f"{max(vals):.4g}" if vals else "—")
        lines.append(f"| `{m}` | " + " | ".join(cells) + " |")
    return lines


def write_report(out: Path, results: list[dict], table: dict, command: str, wall_s: float) -> None:
    ok = [r for r in results if "ratios" in r]
    rej = [r for r in results if "rejected" in r]
    lines = [
        "# Bound tightness over a grid of configurations",
        "",
        f"Produced by `{command}` in {wall_s:.0f} s: {len(ok)} designs accepted, {len(rej)} rejected "
        "by the flight code's own design check (sampled loop not stable at that period).",
        "",
        "Grid: the paper's point, and every combination of station longitude λ ∈ {−120°, 45°, 179°}, "
        "α ∈ {0.8, 1.2}, the kinematic gains s scaled together by {0.3, 3}, τ ∈ {1000, 5000} s and "
        "T ∈ {5, 60, 1200} s. Each cell: the smallest – largest bound / exact worst case over the "
        "accepted designs and the outputs of the group (q cancels in the ratio). Geographic outputs "
        "linearized (the flight adds the nonlinear remainder, < 1e-4 relative at these box sizes).",
        "",
        "| method | positions | velocities | longitude | latitude | radius |",
        "|---|---|---|---|---|---|",
    ]
    for m in METHODS:
        cells = [fmt(*table[m][g]) if g in table[m] else "—" for g in GROUPS]
        lines.append(f"| `{m}` | " + " | ".join(cells) + " |")
    lines += by_period_lines(ok)
    if rej:
        lines += ["", "Rejected designs:", ""]
        lines += [f"* λ {r['point']['lambda_deg']:g}°, α {r['point']['alpha']:g}, s ×{r['point']['s_scale']:g}, "
                  f"τ {r['point']['tau_s']:g} s, T {r['point']['period_s']:g} s: {r['rejected']}" for r in rej]
    out.mkdir(parents=True, exist_ok=True)
    (out / "grid.md").write_text("\n".join(lines) + "\n")
    (out / "grid.json").write_text(json.dumps({"command": command, "results": results,
                                               "table": {m: {g: list(v) for g, v in t.items()}
                                                         for m, t in table.items()}}, indent=1))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools.bounds_grid", description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, required=True, help="output folder (grid.md, grid.json)")
    ap.add_argument("--quick", action="store_true", help="two configurations only (a smoke test)")
    ap.add_argument("--workers", type=int, default=2, help="parallel gss-design runs (default 2)")
    ap.add_argument("--doc", type=Path, default=None, help="also write the table here (docs/bounds-grid.md)")
    args = ap.parse_args(argv)
    if args.workers < 1:
        ap.error("--workers: at least 1")
    if args.out.exists() and not args.out.is_dir():
        ap.error(f"--out: {args.out} exists and is not a folder")
    if not GSS_DESIGN.exists():
        print(f"bounds_grid: {GSS_DESIGN} is missing: run `make` first", file=sys.stderr)
        return 1
    pts = grid(args.quick)
    t0 = time.monotonic()
    results = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.workers) as ex:
        for i, r in enumerate(ex.map(run_one, pts)):
            results.append(r)
            progress("bounds grid", i + 1, len(pts))
    table = summarize(results)
    command = "make report-bounds-grid" if not args.quick else "python -m tools.bounds_grid --quick"
    write_report(args.out, results, table, command, time.monotonic() - t0)
    if args.doc is not None:
        args.doc.parent.mkdir(parents=True, exist_ok=True)
        args.doc.write_text((args.out / "grid.md").read_text())
    print((args.out / "grid.md").read_text())
    return 0


if __name__ == "__main__":
    from gsscommon.cli import guarded

    sys.exit(guarded("python -m tools.bounds_grid", main))
