"""A campaign's report: percentiles of the figures that matter over its runs, the worst runs,
and plots (histograms, dV against box use, the worst runs' traces)."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

# (column, label, worst is the largest?)
FIGURES = (("delta_v_mps_per_year", "dV (m/s per year)", True),
           ("delta_v_ratio", "dV / the physical minimum over the same days (box law)", True),
           ("max_longitude_error_deg", "max |longitude error| (deg)", True),
           ("max_latitude_error_deg", "max |latitude error| (deg)", True),
           ("max_ellipsoid_level", "max ellipsoid level (<= 1: inside)", True),
           ("guaranteed_fraction", "guaranteed fraction of steps", False),
           ("outside_onboard_ellipsoid", "steps outside the guaranteed bound", True),
           ("steps_outside_guaranteed_set", "steps the truth was outside a set reported as guaranteed", True),
           ("inconsistent_fixes", "fixes the self-check found inconsistent", True))
PERCENTILES = (0, 5, 50, 95, 100)


def percentile_table(df) -> list[str]:
    lines = ["| figure | runs | " + " | ".join(f"p{p}" if p not in (0, 100) else ("min" if p == 0 else "max")
                                              for p in PERCENTILES) + " |",
             "|---|---|" + "---|" * len(PERCENTILES)]
    for col, label, _ in FIGURES:
        if col not in df:
            continue
        vals = np.asarray(df[col].dropna(), dtype=float)
        if vals.size == 0:
            continue
        cells = [f"{np.percentile(vals, p):.4g}" for p in PERCENTILES]
        lines.append(f"| {label.replace('|', chr(92) + '|')} | {vals.size} | " + " | ".join(cells) + " |")
    return lines


def header_lines(camp, meta: dict) -> list[str]:
    """What ran, on what engine, how long; INCOMPLETE when it is."""
    days = f", {camp.duration_days:g} days each" if camp.duration_days else ""
    rate = f", {meta['runs_per_hour']:.0f} runs per hour" if meta["runs_per_hour"] else ""
    engine = (f"; engine overhead {meta['engine_overhead_per_run_s']:.2f} s per run "
              f"({100 * meta['engine_overhead_fraction']:.1f} % of a run's sil.run time)"
              if meta.get("engine_overhead_fraction") is not None else "")
    lines = [f"# Campaign {camp.name}", "", camp.description, "",
             f"* {meta['done']} of {meta['selected']} runs done ({meta['executed']} in this invocation, "
             f"{meta['skipped']} kept from an earlier one), {meta['failures']} failed; base scenario `{camp.base}`, "
             f"seed {camp.seed}{days}.",
             f"* Engine: Dask distributed, scheduler {meta['scheduler']}, {meta['workers']} workers; "
             f"wall {meta['wall_s']:.1f} s{rate}{engine}.", ""]
    if not meta["complete"]:
        why = f" (stopped by {meta['interrupted']}; a re-run into this folder resumes)" if meta.get("interrupted") else ""
        lines[1:1] = ["", f"**INCOMPLETE**: {meta['done']} of {meta['selected']} runs{why}."]
    return lines


def worst_lines(ok, vary: list[str]) -> list[str]:
    """The five runs with the most dV, with their varied inputs."""
    if "delta_v_mps_per_year" not in ok or not len(ok):
        return []
    worst = ok.sort_values("delta_v_mps_per_year", ascending=False).head(5)
    lines = ["## The runs with the most dV", "",
             "| run | dV m/s/yr | max lon deg | max lat deg | max level | " +
             " | ".join(v[3:] for v in vary) + " |", "|---|---|---|---|---|" + "---|" * len(vary)]
    for _, r in worst.iterrows():
        lines.append(f"| {int(r['run_id'])} | {r['delta_v_mps_per_year']:.4g} | {_g(r.get('max_longitude_error_deg'))} "
                     f"| {_g(r.get('max_latitude_error_deg'))} | {_g(r.get('max_ellipsoid_level'))} | "
                     + " | ".join(_cell(r[v]) for v in vary) + " |")
    return lines + [""]


def write(out: Path, camp, df, results: list[dict], meta: dict, streams: tuple[str, ...] = ()) -> None:
    """report.md and campaign.png of a campaign; streams: the per-run seed fields (not varied inputs)."""
    if "guaranteed_steps" in df and "steps" in df:
        df["guaranteed_fraction"] = df["guaranteed_steps"] / df["steps"].where(df["steps"] > 0)
    ok = df[df["error"].isna()] if "error" in df else df
    lines = header_lines(camp, meta)
    lines += ["## Distribution over the completed runs", ""] + percentile_table(ok) + [""]
    # the varied inputs (the per-run seeds are in runs.parquet, not worth a column here)
    vary = sorted(k for k in df.columns if k.startswith("in.") and k[3:] not in streams)
    if "steps_outside_guaranteed_set" in ok:
        bad = ok[ok["steps_outside_guaranteed_set"].fillna(0) > 0]
        lines += [f"Runs not certified (the truth outside a set reported as guaranteed on some step): "
                  f"**{len(bad)}** of {len(ok)}" + (f" (runs {', '.join(str(int(x)) for x in bad['run_id'][:20])})"
                                                    if len(bad) else "") + ".", ""]
    lines += worst_lines(ok, vary)
    failed = df[df["error"].notna()] if "error" in df else df.iloc[0:0]
    if len(failed):
        lines += ["## Failed runs", "", "| run | error |", "|---|---|"]
        for _, r in failed.iterrows():
            lines.append(f"| {int(r['run_id'])} | {str(r['error']).replace('|', '/')} |")
        lines.append("")
    lines += ["Files: runs.parquet (one row per run: run_id, its inputs `in.*`, its summary keys), campaign.json, "
              "runs/ (each run's result as it arrived), campaign.png."]
    (out / "report.md").write_text("\n".join(lines) + "\n")
    plot(out, camp, ok, results)


def _g(x) -> str:
    return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.3g}"


def _cell(x) -> str:
    if isinstance(x, str) and x.startswith("["):
        return ", ".join(f"{v:.3g}" for v in json.loads(x))
    return f"{x:.4g}" if isinstance(x, float) else str(x)


def plot(out: Path, camp, ok, results: list[dict]) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 3, figsize=(14, 8))
    for ax, (col, label, _) in zip(axes.flat[:4], FIGURES[:4], strict=True):
        vals = np.asarray(ok[col].dropna(), dtype=float) if col in ok else np.zeros(0)
        if vals.size:
            ax.hist(vals, bins=max(5, min(40, vals.size // 3)), color="tab:blue", alpha=0.8)
        ax.set_xlabel(label)
        ax.set_ylabel("runs")
        ax.grid(True, alpha=0.3)
    ax = axes.flat[4]
    if "delta_v_mps_per_year" in ok and len(ok):
        ax.scatter(ok["max_longitude_error_deg"], ok["delta_v_mps_per_year"], s=12, color="tab:orange")
    ax.set_xlabel("box use: max |longitude error| (deg)")
    ax.set_ylabel("dV (m/s per year)")
    ax.grid(True, alpha=0.3)
    ax = axes.flat[5]
    worst = sorted((r for r in results if not r["error"] and r["series"]),
                   key=lambda r: -(r["summary"].get("delta_v_mps_per_year") or 0.0))[:3]
    for r in worst:
        s = r["series"]
        ax.plot(np.array(s["t_s"]) / 86400.0, s["lon_err_deg"], lw=0.8, label=f"run {r['run_id']}: longitude")
        ax.plot(np.array(s["t_s"]) / 86400.0, s["lat_err_deg"], lw=0.8, ls="--", label=f"run {r['run_id']}: latitude")
    ax.set_xlabel("time (days)")
    ax.set_ylabel("error (deg)")
    ax.set_title("the runs with the most dV", fontsize=9)
    if worst:
        ax.legend(fontsize=7)
    ax.grid(True, alpha=0.3)
    fig.suptitle(f"campaign {camp.name}: {len(ok)} completed runs")
    fig.tight_layout()
    fig.savefig(out / "campaign.png", dpi=100)
    plt.close(fig)
