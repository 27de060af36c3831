"""make bench: instruction counts per flight-path operation (valgrind callgrind on the host build
at -O2), the bounds' figures of merit (tightness against the exact worst case), the SIL's
throughput with where each lockstep step's time goes, the plant's accuracy against its reference
mode and its speed alone, and the Lyapunov synthesis timing. Writes build/bench/report.md and
report.json."""
from __future__ import annotations

import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from tools.lyapunov_synth import bench as lyapunov_bench

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT / "build" / "bench" / "bench_step"
GSS_DESIGN = ROOT / "build" / "bin" / "gss-design"
OUT = ROOT / "build" / "bench"
OPS = ["control", "predict-normalized", "predict-scaled", "predict-paper", "outputs", "step", "flight-step", "flight-step-box",
       "flight-step-aged"]
N1, N2 = 2000, 4000
METHODS = ["discrete_default", "discrete_tight", "discrete_scaled_trace", "discrete_paper", "continuous_eq28",
           "lyapunov_improved", "lyapunov_paper"]


def instructions(op: str, n: int) -> int:
    """Total instructions of `bench_step OP N` under callgrind."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "cg.out"
        subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", str(BENCH), op, str(n)],
                       check=True, capture_output=True, timeout=600)
        for line in out.read_text().splitlines():
            if line.startswith("summary:"):
                return int(line.split()[1])
    raise RuntimeError(f"bench: no callgrind summary for {op}")


def per_call() -> dict:
    """Instructions per call: the difference between N2 and N1 iterations (the setup cancels)."""
    out = {}
    for op in OPS:
        out[op] = (instructions(op, N2) - instructions(op, N1)) // (N2 - N1)
        print(f"bench: {op:<20s} {out[op]:6d} instructions per call", flush=True)
    return out


def tightness() -> list[dict]:
    """Bound / exact worst case for the paper's gains at T = 10 and 60 s (gss-design, default rule)."""
    rows = []
    for period in (10, 60):
        d = json.loads(subprocess.check_output([str(GSS_DESIGN), "--json", "--period-s", str(period)], timeout=600))
        b = d["bounds"]

        def vals(x):
            return x["position_km"] + [x["longitude_deg"], x["latitude_deg"], x["radius_km"]]

        ex = vals(b["exact"])
        for name in METHODS:
            r = [v / e for v, e in zip(vals(b["methods"][name]), ex, strict=True)]
            rows.append({"period_s": period, "method": name, "x": r[0], "y": r[1], "z": r[2], "longitude": r[3],
                         "latitude": r[4], "radius": r[5], "max": max(r)})
    return rows


# (T s, days, transport, --spin-us: None is sil.run's default, 300 us on two or more CPUs)
SIL_CASES = ((10.0, 5.0, "tcpq", None), (60.0, 30.0, "tcpq", None), (10.0, 5.0, "tcpq", 0),
             (60.0, 30.0, "tcpq", 0), (10.0, 5.0, "udpm", None), (60.0, 30.0, "udpm", None))


REPEATS = 3  # wall-clock on a shared machine: each case three times, interleaved


def sil_run(period: float, days: float, transport: str, spin_us: int | None) -> dict:
    tmp = Path(tempfile.mkdtemp())
    try:
        with (OUT / "sil_bench.log").open("a") as err:
            subprocess.run([sys.executable, "-m", "sil.run", "--scenario", "sil/scenarios/perturbed_30d.toml",
                            "--period-s", repr(period), "--duration-days", repr(days), "--transport", transport,
                            *([] if spin_us is None else ["--spin-us", str(spin_us)]), "--out", str(tmp),
                            "--quiet"],
                           cwd=ROOT, check=True, stdout=subprocess.DEVNULL, stderr=err, timeout=3600)
        return json.loads((tmp / "summary.json").read_text())
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def sil_throughput() -> list[dict]:
    """perturbed_30d (every force) at T = 10 s and 60 s over each LCM transport: simulated s per
    wall s (the median and the range of REPEATS runs), and where one lockstep step's wall time
    goes (microseconds per step, of the median run)."""
    runs = {case: [] for case in SIL_CASES}
    for _ in range(REPEATS):
        for case in SIL_CASES:
            runs[case].append(sil_run(*case))
    rows = []
    for (period, days, transport, spin_us), summaries in runs.items():
        summaries.sort(key=lambda s: s["throughput_sim_s_per_wall_s"])
        mid = summaries[len(summaries) // 2]
        n = mid["steps"]
        rows.append({"period_s": period, "days": days,
                     "transport": transport + ("" if spin_us is None else f", --spin-us {spin_us}"),
                     "steps": n, "throughput": mid["throughput_sim_s_per_wall_s"],
                     "throughput_range": [summaries[0]["throughput_sim_s_per_wall_s"],
                                          summaries[-1]["throughput_sim_s_per_wall_s"]],
                     "us_per_step": {k: v / n * 1e6 for k, v in mid["wall_split_s"].items()}})
    return rows


def plant_accuracy() -> dict:
    """tools.plant_accuracy over 2 days (the 30-day figures: make plant-accuracy)."""
    out = OUT / "plant"
    subprocess.run([sys.executable, "-m", "tools.plant_accuracy", "--days", "2", "--quiet", "--out", str(out)],
                   cwd=ROOT, check=True, stdout=subprocess.DEVNULL, timeout=3600)
    return json.loads((out / "accuracy.json").read_text())


def economy() -> dict:
    """The box law's year (station_keeping_1y): dV against the minimum, the box, and the cycle's
    code and stack on cortex-m7 (make cross's report, the same build)."""
    with tempfile.TemporaryDirectory() as tmp:
        proc = subprocess.run([sys.executable, "-m", "sil.run", "--scenario", "sil/scenarios/station_keeping_1y.toml",
                               "--out", tmp, "--quiet"], cwd=ROOT, capture_output=True, text=True, timeout=1800)
        if proc.returncode != 0:
            raise RuntimeError(f"bench: station_keeping_1y failed: {proc.stderr[-2000:]}")
        s = json.loads((Path(tmp) / "summary.json").read_text())
    cross = json.loads((ROOT / "build" / "cross" / "report.json").read_text())
    m7 = next(t for t in cross["targets"] if t["target"] == "cortex-m7")
    return {k: s[k] for k in ("delta_v_mps_per_year", "delta_v_min_mps_per_year", "delta_v_ratio",
                              "max_longitude_error_deg", "max_latitude_error_deg", "guaranteed_box_deg",
                              "outside_onboard_ellipsoid", "saturated_steps", "wall_s")} | {
        "cortex_m7_cycle_code_bytes": m7["cycle_code_bytes"], "cortex_m7_cycle_stack_bytes": m7["cycle_stack_bytes"],
        "budget": cross["budget"]}


def pil_throughput() -> dict:
    """The paper's scenario with the flight node on the emulated Cortex-M7 (sil.run --pil): the
    lockstep's speed and the board's instructions (exact under -icount, whatever the load)."""
    with tempfile.TemporaryDirectory() as tmp:
        proc = subprocess.run([sys.executable, "-m", "sil.run", "--pil", "--scenario", "sil/scenarios/paper.toml",
                               "--out", tmp, "--quiet"], cwd=ROOT, capture_output=True, text=True, timeout=3600)
        if proc.returncode != 0:
            raise RuntimeError(f"bench: the PIL run failed: {proc.stderr[-2000:]}")
        s = json.loads((Path(tmp) / "summary.json").read_text())
    return {"scenario": "paper", "steps": s["steps"], "wall_s": s["wall_s"],
            "throughput": s["throughput_sim_s_per_wall_s"], "ms_per_step": 1e3 * s["wall_s"] / max(s["steps"], 1),
            "init_instructions": s["pil"]["init_instructions"], "per_message": s["pil"]["instructions_per_message"],
            "by_mode": s["pil"]["instructions_per_step_by_mode"], "stack_bytes_max": s["pil"]["stack_bytes_max"]}


def board_costs() -> dict:
    """targets/mps2-an500/wcet.c on the emulated Cortex-M7 (sil.pil.wcet_costs): the start-up (the
    design on board, its export, its load from a blob, the blob's CRC) and the cycle per path, in
    instructions, keyed "CASE_PARAM"; "design_bytes" is the blob's size."""
    from sil import pil
    costs = pil.wcet_costs()
    rows = {f"{name}_{p}": n for (name, p), n in costs.items()}
    rows["design_bytes"] = next(p for (name, p) in costs if name == "design_load")
    return rows


def _md_head(r: dict) -> list[str]:
    """The host's instructions per call and the SIL throughput."""
    lines = ["# Benchmarks", "",
             "Host x86-64, gcc -O2, instructions counted by valgrind callgrind as the difference",
             f"between {N2} and {N1} iterations (setup cancels): `make bench`.", "",
             "| operation | instructions per call |", "|---|---|"]
    lines += [f"| {op} | {n} |" for op, n in r["instructions_per_call"].items()]
    lines += ["", "step = control command + normalized predict + outputs (the bound work of one cycle);",
              "flight-step = gss_flight_step in NOMINAL: validation, mode logic, command, bound update, outputs.",
              "flight-step-aged = the same with fixes half a period old (brought to the cycle time).",
              "flight-step-box = the box law's cycle (station_keeping_1y's configuration): the reference's RK4",
              "step in the onboard model (4 evaluations of EGM96 4x4, the analytic Sun and Moon, SRP), the",
              "plan, the tracking law and the bound.", "",
              "## SIL throughput", "",
              "perturbed_30d (EGM96 4x4, Sun, Moon, SRP at every stage), lockstep over LCM in a private",
              "network namespace (tcpq: this runner as the hub on 127.0.0.1; udpm: multicast on lo).",
              "Microseconds per step: publishing the state; the work done while the node computes (the",
              "previous step's record, this step's disturbance, the event log); the rest of the wait for",
              "the node's reply; the plant's period; everything else (start-up, progress).", "",
              f"Simulated s per wall s: the median of {REPEATS} runs (the range in brackets); the split is",
              "the median run's.", "",
              "| T (s) | days | transport | simulated s / wall s | publish | overlapped | wait | plant | other |",
              "|---|---|---|---|---|---|---|---|---|"]
    for row in r["sil"]:
        us = row["us_per_step"]
        lo, hi = row["throughput_range"]
        lines.append(f"| {row['period_s']:g} | {row['days']:g} | {row['transport']} | {row['throughput']:,.0f} "
                     f"({lo:,.0f}–{hi:,.0f}) | "
                     f"{us['publish']:.0f} | {us['overlapped']:.0f} | {us['wait']:.0f} | {us['plant']:.0f} | "
                     f"{us['other']:.0f} |")
    return lines


def _md_economy(r: dict) -> list[str]:
    lines = []
    e = r["economy"]
    lines += ["", "## Box law: station_keeping_1y (a year at 45 deg E, every force, umax 1e-7 km/s^2)", "",
              f"dV {e['delta_v_mps_per_year']:.2f} m/s per year against the physical minimum "
              f"{e['delta_v_min_mps_per_year']:.2f}: **{e['delta_v_ratio']:.3f} x**; true longitude within "
              f"{e['max_longitude_error_deg']:.4f} deg, latitude {e['max_latitude_error_deg']:.4f} deg; guaranteed "
              f"box {e['guaranteed_box_deg']['longitude']:.4f} x {e['guaranteed_box_deg']['latitude']:.4f} deg; "
              f"{e['outside_onboard_ellipsoid']} steps outside the guaranteed set, {e['saturated_steps']} saturated; "
              f"{e['wall_s']:.0f} s wall for the year.", "",
              f"One flight cycle on cortex-m7 (make cross, -O2): {e['cortex_m7_cycle_code_bytes']} B of code, "
              f"{e['cortex_m7_cycle_stack_bytes']} B of stack (budget {e['budget']['code_bytes']} B, "
              f"{e['budget']['stack_bytes']} B)."]
    return lines


def _md_plant(r: dict) -> list[str]:
    lines = []
    pa = r["plant_accuracy"]
    lines += ["", f"## Plant accuracy and speed alone ({pa['days']:g} days of free drift, every force)", "",
              "| run | max / final distance from the reference (km) | simulated s / wall s |", "|---|---|---|"]
    for key, val in pa["fast_vs_reference_km"].items():
        lines.append(f"| compiled plant, T = {key} s | {val['max']:.2e} / {val['final']:.2e} | "
                     f"{pa['fast_throughput_sim_s_per_wall_s'][key]:,.0f} |")
    a = pa["analytic_ephemeris_vs_de421_km"]
    acc = pa["analytic_ephemeris_accel_error_kmps2"]
    lines += [f"| analytic Sun/Moon instead of DE421 (acceleration error: max {acc['max']:.1e}, "
              f"rms {acc['rms']:.1e} km/s^2) | {a['max']:.2e} / {a['final']:.2e} | |", "",
              "## Lyapunov synthesis on Condor-E (seed 002)", ""]
    return lines


def _md_rest(r: dict) -> list[str]:
    """The Lyapunov synthesis, the campaigns, the PIL and the board, the tightness."""
    b = r["board"]
    n = b["design_bytes"]
    lines = []
    d = r["lyapunov_condor"]
    lines += [f"Both methods on the same {d['trajectories']} trajectories x {d['N']} times (sampling "
              f"{d['sampling_s']:.2f} s), wall-clock, same process:", "",
              "| method | solver wall s | J_st |", "|---|---|---|",
              f"| lp (HiGHS) | {d['lp_s']:.3f} | {d['lp_J_st']:g} |",
              f"| statistical (differential evolution, {d['statistical_evaluations']} evaluations) | "
              f"{d['statistical_s']:.3f} | {d['statistical_J_st']:g} |", "",
              f"Ratio statistical / lp: {d['ratio_statistical_over_lp']:.0f}.", "",
              "## Campaigns (sil.campaign on a local Dask cluster)", "",
              f"{r['campaign']['runs']} runs of perturbed_30d, {r['campaign']['days']:g} day each: "
              + "; ".join(f"{w} worker{'s' if w > 1 else ''}: {r['campaign'][f'workers_{w}']['runs_per_hour']:.0f} runs "
                          f"per hour, engine overhead "
                          f"{100 * r['campaign'][f'workers_{w}']['engine_overhead_fraction']:.1f} %" for w in (1, 2))
              + f"; scaling 2/1 = {r['campaign']['scaling_2_over_1']:.2f}.", "",
              "## Processor in the loop (sil.run --pil: the flight node on QEMU's Cortex-M7)", "",
              f"paper ({r['pil']['steps']} steps): {r['pil']['throughput']:,.0f} simulated s per wall s "
              f"({r['pil']['ms_per_step']:.1f} ms per step, {r['pil']['wall_s']:.1f} s of lockstep); board init "
              f"{r['pil']['init_instructions'][0]:,} instructions; per state message median "
              f"{r['pil']['per_message']['median']:,.0f}, max {r['pil']['per_message']['max']:,} instructions; "
              f"stack {r['pil']['stack_bytes_max']:,} B.", "",
              "Board start-up and cycles (targets/mps2-an500/wcet.c, instructions): design on board "
              f"{b['init_0']:,}; design blob ({b['design_bytes']:,} B) export {b[f'design_export_{n}']:,}, load "
              f"{b[f'design_load_{n}']:,} (its CRC {b[f'crc32_{n - 4}']:,}); paper law NOMINAL {b['nominal_100']:,}, "
              f"per missed period {(b['gap_100'] - b['gap_10']) / 90:,.0f}; box law ordinary cycle "
              f"{b['box_steady_1']:,}, longest of two days {b['box_nominal_2880']:,}.", "",
              "## Tightness (bound / exact worst case, paper's gains, alpha = 1)", "",
              "| T (s) | method | x | y | z | longitude | latitude | radius |", "|---|---|---|---|---|---|---|---|"]
    for t in r["tightness"]:
        cells = " | ".join(f"{t[k]:.4g}" for k in ("x", "y", "z", "longitude", "latitude", "radius"))
        lines.append(f"| {t['period_s']:g} | {t['method']} | {cells} |")
    return lines




def report_md(r: dict) -> str:
    return "\n".join([*_md_head(r), *_md_economy(r), *_md_plant(r), *_md_rest(r)]) + "\n"


def main() -> int:
    if shutil.which("valgrind") is None:
        print("bench: valgrind not found (apt-get install valgrind)", file=sys.stderr)
        return 1
    for path in (BENCH, GSS_DESIGN):
        if not path.exists():
            print(f"bench: {path} is missing: run `make bench`", file=sys.stderr)
            return 1
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "sil_bench.log").write_text("")
    r = {"instructions_per_call": per_call()}
    r["tightness"] = tightness()
    r["sil"] = sil_throughput()
    for row in r["sil"]:
        print(f"bench: SIL perturbed_30d at T = {row['period_s']:g} s over {row['transport']}: "
              f"{row['throughput']:,.0f} simulated s per wall s (range {row['throughput_range'][0]:,.0f}-"
              f"{row['throughput_range'][1]:,.0f})")
    r["economy"] = economy()
    e = r["economy"]
    print(f"bench: box law, a year at 45 deg E: dV {e['delta_v_mps_per_year']:.2f} m/s per year = "
          f"{e['delta_v_ratio']:.3f} x the minimum; cortex-m7 cycle {e['cortex_m7_cycle_code_bytes']} B code, "
          f"{e['cortex_m7_cycle_stack_bytes']} B stack")
    r["plant_accuracy"] = plant_accuracy()
    for key, val in r["plant_accuracy"]["fast_vs_reference_km"].items():
        print(f"bench: plant T = {key} s: {val['final']:.2e} km from the reference after "
              f"{r['plant_accuracy']['days']:g} days")
    from tools import campaign_bench
    r["campaign"] = c = campaign_bench.measure()
    print(f"bench: campaign of {c['runs']} x {c['days']:g} day: {c['workers_1']['runs_per_hour']:.0f} runs per hour on "
          f"1 worker, {c['workers_2']['runs_per_hour']:.0f} on 2 ({c['scaling_2_over_1']:.2f}x); engine overhead "
          f"{100 * c['workers_2']['engine_overhead_fraction']:.1f} % of a run's sil.run time")
    r["pil"] = p = pil_throughput()
    print(f"bench: PIL paper: {p['throughput']:,.0f} simulated s per wall s ({p['ms_per_step']:.1f} ms per step); "
          f"{p['per_message']['median']:,.0f} instructions per state message (max {p['per_message']['max']:,})")
    r["board"] = b = board_costs()
    print(f"bench: board: design on board {b['init_0']:,} instructions, design load "
          f"{b['design_load_' + str(b['design_bytes'])]:,}")
    r["lyapunov_condor"] = lyapunov_bench.measure()
    d = r["lyapunov_condor"]
    print(f"bench: Lyapunov synthesis on Condor-E: lp {d['lp_s']:.3f} s, statistical {d['statistical_s']:.3f} s "
          f"({d['statistical_evaluations']} evaluations), ratio {d['ratio_statistical_over_lp']:.0f}")
    for t in r["tightness"]:
        print(f"bench: T={t['period_s']:3g} s {t['method']:<22s} max bound/exact {t['max']:.4g}")
    (OUT / "report.json").write_text(json.dumps(r, indent=1))
    (OUT / "report.md").write_text(report_md(r))
    print(f"bench: wrote {OUT / 'report.md'} and {OUT / 'report.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
