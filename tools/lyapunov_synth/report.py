"""Report of the statistical Lyapunov synthesis: every method on Condor-E and on the GEO loop.

Usage: python -m tools.lyapunov_synth.report --out DIR [--quick]
Writes DIR/report.md, one JSON and one PNG per run (the CLI's), and DIR/condor_c_sweep.png.
--quick uses fewer trajectories (for tests); the figures in docs/tools.md come from the full run.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from tools.lyapunov_synth import condor
from tools.lyapunov_synth.cli import build_parser, run
from tools.lyapunov_synth.problem import ProblemError

RUNS = [  # (problem, method, require_pd, extra flags)
    ("condor", "lp", False, ["--c-sweep"]),
    ("condor", "statistical", False, []),
    ("condor", "lp", True, []),
    ("condor", "statistical", True, []),
    ("geo", "lp", False, []),
    ("geo", "lp", True, []),
    ("geo", "statistical", False, []),
    ("geo", "statistical", True, []),
]


def tag(problem, method, pd):
    return f"{problem}_{method}{'_pd' if pd else ''}"


def fmt(x, digits=3):
    return f"{x:.{digits}g}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools.lyapunov_synth.report", description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=Path, required=True, help="output directory")
    ap.add_argument("--quick", action="store_true", help="10 trajectories per problem (tests)")
    ap.add_argument("--quiet", action="store_true", help="no progress output")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    results = {}
    for i, (prob, method, pd, extra) in enumerate(RUNS):
        name = tag(prob, method, pd)
        flags = [prob, "--method", method, "--json", str(args.out / f"{name}.json"),
                 "--png", str(args.out / f"{name}.png")] + extra
        if pd:
            flags.append("--require-pd")
        if args.quick:
            flags += ["--trajectories", "10"]
        if args.quiet:
            flags.append("--quiet")
        else:
            print(f"[{i + 1}/{len(RUNS)}] {name}", file=sys.stderr)
        cli_args = build_parser().parse_args(flags)
        try:
            out, _ = run(cli_args)
        except ProblemError as exc:
            print(f"report: {name}: {exc}", file=sys.stderr)
            return 2
        (args.out / f"{name}.json").write_text(json.dumps(out, indent=2) + "\n")
        results[name] = out
    plot_c_sweep(results["condor_lp"]["c_sweep"], args.out / "condor_c_sweep.png")
    (args.out / "report.md").write_text(markdown(results))
    print(f"report: {args.out / 'report.md'}")
    return 0


def plot_c_sweep(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    c = np.array([r["c_per_m"] for r in rows])
    x = np.where(c > 0.0, c, c[c > 0.0].min() / 10.0)  # c = 0 drawn one decade left
    fig, ax = plt.subplots(1, 2, figsize=(11, 3.8))
    ax[0].semilogx(x, [r["lp_J_st"] for r in rows], "o-", label="LP form synthesized at this c")
    ax[0].semilogx(x, [r["J_st_of_this_run_form"] for r in rows], "s--",
                   label=f"form synthesized at c = {condor.C_DEFAULT_PER_M:.2g}")
    ax[0].axvline(condor.C_DEFAULT_PER_M, color="0.6", lw=0.8)
    ax[0].set_xlabel("drag factor c (1/m); leftmost point: c = 0")
    ax[0].set_ylabel("J_st (of N = 93)")
    ax[0].legend(fontsize=8)
    ax[1].semilogx(x, [abs(r["table3_last_row_state_error"][0]) for r in rows], "o-")
    ax[1].set_xlabel("drag factor c (1/m)")
    ax[1].set_ylabel("|xi error| at Table 3's last row (m/s)")
    ax[1].set_yscale("log")
    ax[1].axvline(condor.C_DEFAULT_PER_M, color="0.6", lw=0.8)
    fig.suptitle("Condor-E: J_st against the drag factor (left); Table 3 reproduction by sequential "
                 "Euler (right)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def markdown(r: dict) -> str:
    out = ["# Statistical synthesis of Lyapunov functions (seed 002)", "",
           "`make lyapunov` (python -m tools.lyapunov_synth.report). Each run's JSON and plot sit next "
           "to this file.", "", "> " + r["condor_lp"]["caveat"], ""]
    head = ("| run | J_st start → end | margin δ | out of sample: violating points | positive definite | "
            "verdict | solver | wall s |\n|---|---|---|---|---|---|---|---|")
    for prob in ("condor", "geo"):
        out += [f"## {'Condor-E (eq. 8)' if prob == 'condor' else 'GEO station keeping (seed 000 loop)'}", "", head]
        for name, res in r.items():
            if res["problem"] != prob:
                continue
            oos = res["out_of_sample"]
            out.append(f"| {name} | {fmt(res['J_initial'])} → {fmt(res['J_final'])} | {fmt(res['margin_delta'])} | "
                       f"{oos['violations']} of {oos['points']} ({fmt(100 * oos['violation_rate'])} %) | "
                       f"{'yes' if res['positive_definite'] else 'no'} | "
                       f"{'certified on the samples' if res['verdict']['certified'] else 'not certified'} | "
                       f"{res['solver']['name']} | "
                       f"{res['wall_time_s']:.1f} |")
        if prob == "geo":
            fp = r["geo_lp"]["flight_P"]
            out.append(f"| flight P(C = I) | – → {fmt(fp['J_st'])} | {fmt(fp['margin_delta'])} | "
                       f"{fmt(100 * fp['out_of_sample_violation_rate'])} % | yes | – | gss-design (gss_lyap6) | – |")
        out.append("")
        if prob == "condor":
            out += condor_section(r)
        else:
            out += geo_section(r)
    return "\n".join(out) + "\n"


def condor_section(r):
    lp = r["condor_lp"]
    st = r["condor_statistical"]
    pap = lp["paper"]
    lines = [f"Samples: {lp['trajectories']} trajectories × N = {lp['grid']['N']} times "
             f"({lp['grid']['t_first_s']:g}–{lp['grid']['t_last_s']:g} s every {lp['grid']['dt_s']:g} s), "
             f"factors uniform on the paper's box, c = {lp['c']:.3g} 1/m, integrator {lp['integrator']}. "
             f"J_st of the zero form = N = {fmt(lp['J_initial'])} (the paper starts at {pap['J_initial']}).", "",
             "Coefficients a1…a10 of eq. (9) (nondimensional coordinates):", "",
             "| | " + " | ".join(f"a{i + 1}" for i in range(10)) + " |", "|---|" + "---|" * 10]
    for name in ("condor_lp", "condor_statistical", "condor_lp_pd", "condor_statistical_pd"):
        lines.append(f"| {name} | " + " | ".join(f"{a:.4g}" for a in r[name]["coefficients"]) + " |")
    lines.append("| paper | " + " | ".join(f"{a:.4g}" for a in pap["coefficients"]) + " |")
    t3 = pap["table3"]
    lines += ["",
              f"The statistical search stopped at generation {st['solver']['generations']} "
              f"({st['solver']['evaluations']} candidates of a budget of {st['solver']['budget_evaluations']}).",
              "",
              "**Against the paper.** The published coefficients give "
              f"J_st = {fmt(pap['J_st_of_paper_coefficients_on_our_samples'])} on these samples: their form is "
              f"indefinite (eigenvalues {', '.join(fmt(e) for e in pap['paper_form_eigenvalues'])}) and negative "
              f"along Table 3's own trajectory (v = {fmt(t3[0]['v_of_paper_coefficients'], 4)} at its first row, "
              f"where the paper prints {t3[0]['paper_v']}), so they cannot be the coefficients behind "
              "Table 3's v column (a misprint of signs or of the monomial order is likely, but no "
              "assignment of the ten coefficients to the monomials reproduces the column either: the "
              f"best misses v by {fmt(pap['checks']['best_reordering_v_error'])}). Table 3's states, on the other hand, "
              "are reproduced by eq. (8) integrated with a sequential Euler scheme at the 14 s step "
              "(ξ updated first, each component using the latest values):", "",
              "| t (Table 3) | paper ξ, r, V, w | sequential Euler from row 1 |", "|---|---|---|"]
    for row in t3:
        ps = row["paper_state"]
        es = row["sequential_euler_state"]
        lines.append(f"| {row['t_table_s']:g} s | {ps[0]:.4f}; {ps[1]:.0f}; {ps[2]:.3f}; {ps[3] * 1e3:.6f}e-3 | "
                     f"{es[0]:.4f}; {es[1]:.0f}; {es[2]:.3f}; {es[3] * 1e3:.6f}e-3 |")
    chk = pap["checks"]
    lines += ["", f"At 1302 s the Euler run misses the printed row by {', '.join(fmt(e) for e in chk['table3_error'])} "
              f"(ξ, r, V, w), within what half a unit of each printed digit of the first row moves it "
              f"({', '.join(fmt(e) for e in chk['rounding_spread'])}). The adaptive DOP853 solution differs from "
              f"the Euler one by {fmt(chk['dop853_minus_euler'][1])} m in r at that time; the synthesis uses DOP853 "
              "by default (`--integrator sequential-euler` reproduces the paper's sampling).", "",
              "**Drag factor.** c is not given in the paper. Table 3 constrains it only weakly: "
              f"the ξ error at its last row stays within the rounding spread ({fmt(chk['rounding_spread'][0])} m/s) "
              f"up to c = {max(row['c_per_m'] for row in lp['c_sweep'] if abs(row['table3_last_row_state_error'][0]) <= chk['rounding_spread'][0]):.3g} "
              "1/m in the sweep and grows past it. J_st hardly depends on c over the physical range: over the "
              f"factor box r w² − a/r² starts anywhere in {fmt(chk['radial_accel_range_mps2'][0])} … "
              f"{fmt(chk['radial_accel_range_mps2'][1])} m/s², against {fmt(chk['drag_accel_mps2'])} m/s² of drag, so "
              "the trajectories are shaped by the inconsistent initial (r, V, w), not by drag:", "",
              "| c (1/m) | LP J_st | LP margin δ | J_st of the c = 5e-15 form | ξ error at Table 3's end (m/s) |",
              "|---|---|---|---|---|"]
    for row in lp["c_sweep"]:
        lines.append(f"| {row['c_per_m']:.3g} | {fmt(row['lp_J_st'])} | {fmt(row['lp_delta'])} | "
                     f"{fmt(row['J_st_of_this_run_form'])} | {fmt(row['table3_last_row_state_error'][0])} |")
    lines += ["", "![c sweep](condor_c_sweep.png)", "", "![Condor-E, LP](condor_lp.png)", "",
              "**Reading.** Both methods reach J_st = 0, as the paper does, but the margin of the best form is "
              f"tiny (δ = {fmt(lp['margin_delta'])}): the certificate rests on cancellations, fresh trajectories "
              f"violate it ({r['condor_lp']['out_of_sample']['violations']} points by the LP form, "
              f"{r['condor_statistical']['out_of_sample']['violations']} by the statistical one), and no positive "
              f"definite form has a positive margin (the SDP's optimum is δ = {fmt(r['condor_lp_pd']['margin_delta'])}). "
              "These are not trajectories near an equilibrium: v(x) is a function decreasing along a quarter of "
              "an orbit, which says little about stability.", ""]
    return lines


def geo_section(r):
    g = r["geo_lp"]
    fp = g["flight_P"]
    lines = [f"Samples: {g['trajectories']} trajectories × N = {g['grid']['N']} times (every "
             f"{g['grid']['dt_s']:g} s for {g['grid']['duration_s'] / 3600:g} h) of the nonlinear motion (eq. 5) "
             "under the continuous law of eqs. (21)-(22); factors α ∈ [0.8, 1.2] and the initial position "
             "deviation (±300 km per axis), zero initial velocity deviation; x^ = Z / (100 km, 0.01 km/s).", "",
             "Eigenvalues of the forms (each scaled to max |a_p| = 1):", "",
             "| form | eigenvalues |", "|---|---|"]
    for name in ("geo_lp", "geo_lp_pd", "geo_statistical", "geo_statistical_pd"):
        res = r[name]
        ev = np.array(res["form_eigenvalues"]) / max(np.abs(res["coefficients"]).max(), 1e-300)
        lines.append(f"| {name} | {', '.join(fmt(e) for e in ev)} |")
    lines += [f"| flight P(C = I) | {', '.join(fmt(e) for e in fp['form_eigenvalues'])} |", "",
              "**Reading.** The flight code's P (A_Cᵀ P + P A_C = −I at α = 1, linear loop) certifies every "
              f"sampled point of the nonlinear, α-uncertain loop (J_st = {fmt(fp['J_st'])}, margin "
              f"{fmt(fp['margin_delta'])}). The LP finds a form with {fmt(g['margin_delta'] / fp['margin_delta'])}× "
              f"that margin, {'positive definite without being asked' if g['positive_definite'] else 'not positive definite'}, "
              f"with {g['out_of_sample']['violations']} violations on fresh trajectories. The statistical search "
              f"reaches J_st = {fmt(r['geo_statistical']['J_final'])} with a form that is "
              f"{'positive definite' if r['geo_statistical']['positive_definite'] else 'indefinite (v > 0 only where the samples went)'} "
              f"and fails out of sample on {fmt(100 * r['geo_statistical']['out_of_sample']['violation_rate'])} % "
              "of the points: J_st counts violations and has no notion of margin.", "", "![GEO, LP](geo_lp.png)", ""]
    return lines


if __name__ == "__main__":
    from gsscommon.cli import guarded

    sys.exit(guarded("python -m tools.lyapunov_synth.report", main))
