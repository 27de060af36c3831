"""Command line: python -m tools.lyapunov_synth {condor,geo} --method {statistical,lp} --json FILE.

Exit status: 0 certified on the samples (v > 0 and dv/dt <= 0 at every synthesis point and at
every point of the fresh validation trajectories, and a positive definite form when
--require-pd asks for one); 1 not certified (the JSON is still written and says why); 2 a bad
command line or problem definition; 3 an internal error.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import textwrap
import time
from pathlib import Path

import numpy as np

from tools.lyapunov_synth import condor, geo
from tools.lyapunov_synth.problem import (
    ProblemError,
    Samples,
    coefficients_of,
    design_matrices,
    form_matrix,
    j_st,
    sample,
    trajectory,
)
from tools.lyapunov_synth.synth import CAVEAT, evaluate, lp_margin, synth_lp, synth_statistical

EXIT_OK, EXIT_NOT_CERTIFIED, EXIT_USAGE = 0, 1, 2


def _positive_int(name):
    def parse(text):
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be an integer, got {text!r}") from None
        if value < 1:
            raise argparse.ArgumentTypeError(f"{name} must be >= 1, got {value}")
        return value
    return parse


def _finite(name, minimum=None, strict=False):
    def parse(text):
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}") from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"{name} must be finite, got {text!r}")
        if minimum is not None and (value < minimum or (strict and value == minimum)):
            raise argparse.ArgumentTypeError(f"{name} must be {'>' if strict else '>='} {minimum}, "
                                             f"got {value}")
        return value
    return parse


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="python -m tools.lyapunov_synth",
        description="Statistical synthesis of a quadratic Lyapunov function (seed 002) from "
                    "simulated trajectories: the paper's search (statistical) or the exact "
                    "linear program (lp).",
        epilog="A sampled certificate is evidence, not proof. Exit status: 0 certified on the "
               "samples (J_st = 0 on the synthesis and the fresh trajectories; positive definite if "
               "--require-pd), 1 not certified, 2 bad input, 3 internal error.")
    sub = ap.add_subparsers(dest="problem", required=True, metavar="{condor,geo}")
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--method", choices=["statistical", "lp"], default="lp",
                        help="statistical: differential evolution on J_st (eq. 7); lp: maximize "
                             "the normalized margin with HiGHS [lp]")
    common.add_argument("--json", type=Path, required=True, metavar="FILE", help="write the result here")
    common.add_argument("--png", type=Path, metavar="FILE", help="plot trajectories, v and dv/dt here")
    common.add_argument("--trajectories", type=_positive_int("--trajectories"), help="L, trajectories "
                        "for the synthesis")
    common.add_argument("--validation-trajectories", type=_positive_int("--validation-trajectories"),
                        help="fresh trajectories for the out-of-sample check [same as L]")
    common.add_argument("--seed", type=int, default=1, help="seed of the factor sampling and of the "
                        "optimizer [1]; the validation set uses seed + 1000")
    common.add_argument("--require-pd", action="store_true",
                        help="require a positive definite form (lp becomes an SDP: cvxpy + Clarabel)")
    common.add_argument("--maxiter", type=_positive_int("--maxiter"), default=300,
                        help="statistical: generations of differential evolution [300]")
    common.add_argument("--popsize", type=_positive_int("--popsize"), default=20,
                        help="statistical: population = popsize x number of coefficients [20]")
    common.add_argument("--bound", type=_finite("--bound", 0.0, strict=True), default=1e6,
                        help="statistical: coefficient bounds +-BOUND (eq. 7) [1e6]")
    common.add_argument("--dt-s", type=_finite("--dt-s", 0.0, strict=True), help="sample step, s")
    common.add_argument("--duration-s", type=_finite("--duration-s", 0.0, strict=True),
                        help="simulated time per trajectory, s")
    common.add_argument("--quiet", action="store_true", help="no progress output (the result is still printed)")

    c = sub.add_parser("condor", parents=[common], help="Condor-E, eq. (8) of seed 002",
                       description="Condor-E (seed 002, eq. 8; see tools/lyapunov_synth/condor.py).")
    c.add_argument("--c", type=_finite("--c", 0.0), default=condor.C_DEFAULT_PER_M,
                   help=f"drag factor c of eq. (8), 1/m [{condor.C_DEFAULT_PER_M:.3g}]")
    c.add_argument("--integrator", choices=["dop853", "sequential-euler"], default="dop853",
                   help="dop853 (scipy, rtol 1e-10) or the paper's sequential Euler at dt [dop853]")
    c.add_argument("--c-sweep", action="store_true",
                   help="also run the LP for c from 0 to 1e-6 1/m and report J_st, the margin and the Table 3 error")

    g = sub.add_parser("geo", parents=[common], help="the GEO station-keeping loop of seed 000",
                       description="GEO station keeping (seed 000, eqs. 5, 21-22) in deviation "
                                   "coordinates; compares with P(C = I) of gss-design.")
    g.add_argument("--max-offset-km", type=_finite("--max-offset-km", 0.0, strict=True), default=300.0,
                   help="initial position deviation range +-X per axis, km [300]")
    return ap


def synthesize(args, design) -> dict:
    if args.method == "lp":
        out = synth_lp(design, require_pd=args.require_pd)
    else:
        out = synth_statistical(design, bound=args.bound, maxiter=args.maxiter, popsize=args.popsize,
                                seed=args.seed, require_pd=args.require_pd, quiet=args.quiet)
    return out


def run(args) -> tuple[dict, int]:
    t_start = time.perf_counter()
    kw = {}
    if args.trajectories:
        kw["trajectories"] = args.trajectories
    if args.dt_s:
        kw["dt_s"] = args.dt_s
    if args.duration_s:
        kw["duration_s"] = args.duration_s
    if args.problem == "condor":
        prob = condor.problem(c_per_m=args.c, **kw)
        prob.integrator = args.integrator
    else:
        prob = geo.problem(max_offset_km=args.max_offset_km, **kw)
    prob.validate()
    samples = sample(prob, args.seed, label=f"{prob.name}: synthesis trajectories", quiet=args.quiet)
    design = design_matrices(prob, samples)
    n_times = samples.t.size
    result = synthesize(args, design)
    coeffs = np.asarray(result["coefficients"], dtype=float)
    fit = evaluate(design, coeffs)
    val_count = args.validation_trajectories or prob.trajectories
    val_samples = sample(prob, args.seed + 1000, trajectories=val_count,
                         label=f"{prob.name}: validation trajectories", quiet=args.quiet)
    val_design = design_matrices(prob, val_samples)
    val = evaluate(val_design, coeffs)
    j_initial = float(j_st(design, np.zeros(coeffs.size)))
    out = {
        "problem": prob.name,
        "method": args.method,
        "require_pd": bool(args.require_pd),
        "coefficients": coeffs.tolist(),
        "monomials": [f"{prob.state_names[i]}^2" if i == j else f"{prob.state_names[i]}*{prob.state_names[j]}"
                      for i, j in design.pairs],
        "form_matrix": form_matrix(coeffs, design.pairs, prob.k).tolist(),
        "J_initial": j_initial,
        "J_initial_meaning": "J_st of the zero form (v = 0 fails v > 0 at every point): N",
        "J_final": fit["J_st"],
        "margin_delta": lp_margin(design, coeffs),
        "fit": fit,
        "out_of_sample": {"trajectories": val_count, "seed": args.seed + 1000,
                          "violation_rate": val["violation_rate"], "J_st": val["J_st"],
                          "violations": val["violations"], "points": val["points"],
                          "margin_delta": lp_margin(val_design, coeffs)},
        "positive_definite": fit["positive_definite"],
        "form_eigenvalues": fit["form_eigenvalues"],
        "nondimensionalization": {n: {"x_bar": xb, "unit": u} for n, xb, u in
                                  zip(prob.state_names, prob.x_bar, prob.state_units, strict=True)},
        "factors": [{"name": f.name, "low": f.low, "high": f.high, "unit": f.unit,
                     "distribution": "uniform"} for f in prob.factors],
        "grid": {"duration_s": prob.duration_s, "dt_s": prob.dt_s, "N": n_times,
                 "t_first_s": float(samples.t[0]), "t_last_s": float(samples.t[-1])},
        "trajectories": prob.trajectories,
        "integrator": prob.integrator if prob.integrator != "dop853" else f"dop853 (rtol {prob.rtol:g})",
        "seed": args.seed,
        "solver": result["solver"],
        "solver_wall_s": result["wall_s"],
        "caveat": CAVEAT,
        "constants": prob.extra,
    }
    if args.problem == "condor":
        out["c"] = args.c
        out["c_unit"] = "1/m (drag acceleration c V^2, eq. 8)"
        out["paper"] = condor_comparison(prob, design)
        if args.c_sweep:
            out["c_sweep"] = c_sweep(args, coeffs, kw)
    else:
        out["flight_P"] = geo_comparison(design, val_design, coeffs)
    out["wall_time_s"] = time.perf_counter() - t_start
    out["verdict"] = verdict(out)
    code = EXIT_OK if out["verdict"]["certified"] else EXIT_NOT_CERTIFIED
    if args.png:
        plot(args, prob, samples, val_samples, coeffs, out)
    return out, code


def verdict(out: dict) -> dict:
    """What was shown, in words that match it: certified only when the conditions held at every
    synthesis point and every fresh point (and the form is definite when that was asked for)."""
    reasons = []
    fit, val = out["fit"], out["out_of_sample"]
    if out["J_final"] > 0.0:
        reasons.append(f"v > 0, dv/dt <= 0 fail at {fit['violations']} of {fit['points']} synthesis points")
    if val["violations"] > 0:
        reasons.append(f"they fail at {val['violations']} of {val['points']} points of fresh trajectories")
    if out["require_pd"] and not out["positive_definite"]:
        reasons.append(f"the form is not positive definite (smallest eigenvalue {min(out['form_eigenvalues']):.3g}) "
                       "although --require-pd asked for one")
    certified = not reasons
    if certified:
        text = (f"CERTIFIED ON THE SAMPLES: v > 0 and dv/dt <= 0 at all {fit['points']} synthesis and "
                f"{val['points']} fresh points")
        if not out["positive_definite"]:
            text += ("; the form is NOT positive definite, so v > 0 is shown on the sampled region only, "
                     "not for every state")
    else:
        text = "NOT CERTIFIED: " + "; ".join(reasons)
    return {"certified": certified, "text": text, "reasons": reasons}


def condor_comparison(prob, design) -> dict:
    """The published coefficients and Table 3 against this model."""
    paper_a = np.array(condor.PAPER_COEFFICIENTS)
    reproduced = []
    for r, state in zip(condor.PAPER_TABLE3, condor.table3_run(prob), strict=True):
        reproduced.append({"t_table_s": r[0], "paper_state": list(r[1:5]),
                           "sequential_euler_state": state.tolist(),
                           "paper_v": r[5], "v_of_paper_coefficients": condor.v_of(paper_a, r[1:5])})
    return {"J_initial": condor.PAPER_J_INITIAL, "J_final": condor.PAPER_J_FINAL,
            "checks": condor.paper_checks(prob),
            "coefficients": paper_a.tolist(),
            "J_st_of_paper_coefficients_on_our_samples": float(j_st(design, paper_a)),
            "paper_form_eigenvalues": np.linalg.eigvalsh(form_matrix(paper_a, design.pairs, 4)).tolist(),
            "table3": reproduced}


def table3_error(prob) -> list:
    """Sequential Euler from Table 3's first row to its last, minus the last row (xi, r, V, w)."""
    return (condor.table3_run(prob)[-1] - np.array(condor.PAPER_TABLE3[-1][1:5])).tolist()


C_SWEEP = [0.0, 1e-15, condor.C_DEFAULT_PER_M, 1e-13, 1e-11, 1e-9, 1e-8, 1e-7, 1e-6]


def c_sweep(args, coeffs_nominal, kw) -> list:
    rows = []
    for i, c in enumerate(C_SWEEP):
        prob = condor.problem(c_per_m=c, **kw)
        prob.integrator = args.integrator
        d = design_matrices(prob, sample(prob, args.seed, quiet=True))
        lp = synth_lp(d, require_pd=args.require_pd)
        rows.append({"c_per_m": c, "lp_delta": lp["delta"], "lp_J_st": float(j_st(d, lp["coefficients"])),
                     "J_st_of_this_run_form": float(j_st(d, coeffs_nominal)),
                     "table3_last_row_state_error": table3_error(prob)})
        if not args.quiet:
            from gsscommon.progress import progress
            progress("condor: c sweep", i + 1, len(C_SWEEP))
    return rows


def geo_comparison(design, val_design, coeffs) -> dict:
    from gsscommon.model import run_design

    dj = run_design()
    a_p = coefficients_of(geo.flight_p_nondimensional(dj), design.pairs)
    a_p = a_p / np.abs(a_p).max()
    fit = evaluate(design, a_p)
    val = evaluate(val_design, a_p)
    b = form_matrix(coeffs, design.pairs, design.k)
    b_p = form_matrix(a_p, design.pairs, design.k)
    return {"source": "gss-design --json closed_loop.P_lyapunov_C_identity (flight Lyapunov solver, "
                      "A_C^T P + P A_C = -I, alpha = 1, linear loop), as the form of x^ = Z / x_bar, "
                      "scaled to max |a_p| = 1",
            "coefficients": a_p.tolist(),
            "form_eigenvalues": np.linalg.eigvalsh(b_p).tolist(),
            "J_st": fit["J_st"], "violation_rate": fit["violation_rate"],
            "vdot_positive": fit["vdot_positive"],
            "out_of_sample_violation_rate": val["violation_rate"],
            "margin_delta": lp_margin(design, a_p),
            "synthesized_form_eigenvalues": np.linalg.eigvalsh(b).tolist()}


def _plot_lyapunov_panel(ax, t, fresh_t, vals, fvals, name: str, highlight) -> None:
    """v (its violations: v <= 0) or dv/dt (> 0) over the synthesis and fresh trajectories, and the
    Table 3 trajectory's when there is one."""
    bad, fbad = (vals <= 0.0, fvals <= 0.0) if name == "v" else (vals > 0.0, fvals > 0.0)
    ax.plot(t, vals.T, color="0.75", lw=0.6)
    ax.plot(fresh_t, fvals.T, color="tab:cyan", lw=0.6, alpha=0.6)
    tt = np.broadcast_to(t, vals.shape)
    ft = np.broadcast_to(fresh_t, fvals.shape)
    ax.plot(np.concatenate([tt[bad], ft[fbad]]), np.concatenate([vals[bad], fvals[fbad]]), "o", color="tab:red",
            ms=3, label=f"violations ({int(bad.sum())} synthesis, {int(fbad.sum())} fresh)")
    ax.axhline(0.0, color="k", lw=0.5)
    scale = np.nanmax(np.abs(np.concatenate([vals.ravel(), fvals.ravel()]))) if vals.size else 1.0
    if scale > 0:  # decaying values span decades: linear near 0 (signs visible), log beyond
        ax.set_yscale("symlog", linthresh=max(scale * 1e-6, 1e-300))
    ax.set_ylabel(name)
    ax.legend(fontsize=8, loc="best")
    if highlight is not None:
        hv = highlight[1] if name == "v" else highlight[2]
        hbad = hv <= 0.0 if name == "v" else hv > 0.0
        ax.plot(t, hv, color="tab:blue", lw=1.5)
        if np.any(hbad):  # the reference trajectory is in neither set: its violations on their own
            ax.plot(t[hbad], hv[hbad], "s", color="tab:red", mfc="none", ms=4,
                    label=f"violations on the Table 3 trajectory ({int(hbad.sum())})")
            ax.legend(fontsize=8, loc="best")


def plot(args, prob, samples: Samples, fresh: Samples, coeffs, out) -> None:
    """Trajectories (synthesis grey, fresh blue-grey), v and dv/dt on linear-symmetric axes (so
    that v <= 0 and dv/dt > 0 appear), violating points in red."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    design = design_matrices(prob, samples)
    fdesign = design_matrices(prob, fresh)
    v, vdot = design.phi @ coeffs, design.psi @ coeffs
    fv, fvdot = fdesign.phi @ coeffs, fdesign.psi @ coeffs
    k = prob.k
    ncols = 2
    nrows = (k + 2 + 1) // 2
    fig, axes = plt.subplots(nrows, ncols, figsize=(11, 2.6 * nrows), sharex=True)
    axes = axes.ravel()
    t = samples.t
    highlight = None
    if prob.name == "condor":  # the trajectory of Table 3, from its first row
        x0 = np.array(condor.PAPER_TABLE3[0][1:5])
        one, f_one = trajectory(prob, x0, x0, t, label="Table 3 trajectory")
        d1 = design_matrices(prob, Samples(omega=x0[None], t=t, x=one[None], dxdt=f_one[None]))
        highlight = (one, d1.phi[0] @ coeffs, d1.psi[0] @ coeffs)
    for i in range(k):
        ax = axes[i]
        ax.plot(t, samples.x[:, :, i].T, color="0.75", lw=0.6)
        ax.plot(fresh.t, fresh.x[:, :, i].T, color="tab:cyan", lw=0.6, alpha=0.6)
        if highlight is not None:
            ax.plot(t, highlight[0][:, i], color="tab:blue", lw=1.5, label="from Table 3 row 1")
            ax.plot([r[0] - condor.PAPER_TABLE3[0][0] for r in condor.PAPER_TABLE3],
                    [r[1 + i] for r in condor.PAPER_TABLE3], "o", color="tab:red", ms=4, label="Table 3")
        ax.set_ylabel(f"{prob.state_names[i]} ({prob.state_units[i]})")
    axes[0].plot([], [], color="0.75", label="synthesis trajectories")
    axes[0].plot([], [], color="tab:cyan", label="fresh trajectories")
    axes[0].legend(fontsize=8)
    for ax, vals, fvals, name in ((axes[k], v, fv, "v"), (axes[k + 1], vdot, fvdot, "dv/dt (1/s)")):
        _plot_lyapunov_panel(ax, t, fresh.t, vals, fvals, name, highlight)
    for ax in axes[k + 2:]:
        ax.set_visible(False)
    for ax in axes[max(0, k):k + 2]:
        ax.set_xlabel("t (s)")
    pd = "positive definite" if out["positive_definite"] else "NOT positive definite"
    asked = " (PD required)" if out["require_pd"] else ""
    fig.suptitle(f"{prob.name}: {out['method']}{asked}, form {pd}; J_st = {out['J_final']:g} on "
                 f"{prob.trajectories} trajectories, fresh: {100 * out['out_of_sample']['violation_rate']:.3g} % "
                 f"of points violate\n" + textwrap.fill(out["verdict"]["text"], 130), fontsize=9)
    fig.tight_layout()
    args.png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.png, dpi=110)
    plt.close(fig)


def summary_lines(out: dict) -> list[str]:
    lines = [f"{out['problem']} / {out['method']}{' (positive definite)' if out['require_pd'] else ''}: "
             f"J_st {out['J_initial']:g} -> {out['J_final']:g} on {out['trajectories']} trajectories x "
             f"{out['grid']['N']} times; margin delta = {out['margin_delta']:.3g}",
             f"  out of sample ({out['out_of_sample']['trajectories']} fresh trajectories): "
             f"{out['out_of_sample']['violations']} of {out['out_of_sample']['points']} points violate "
             f"({100 * out['out_of_sample']['violation_rate']:.3g} %), J_st = {out['out_of_sample']['J_st']:g}",
             f"  form eigenvalues: {', '.join(f'{e:.3g}' for e in out['form_eigenvalues'])} "
             f"({'positive definite' if out['positive_definite'] else 'not positive definite'})",
             "  coefficients: " + ", ".join(f"a{i + 1} = {a:.6g}" for i, a in enumerate(out["coefficients"])),
             f"  wall time {out['wall_time_s']:.2f} s (solver {out['solver_wall_s']:.2f} s)",
             "  " + out["caveat"],
             out["verdict"]["text"]]
    return lines


def check_output_file(flag: str, path: Path | None) -> str | None:
    """A message when path cannot be written as a file (checked before the work starts)."""
    if path is None:
        return None
    if path.is_dir():
        return f"{flag} {path}: is a folder, give a file name"
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                return f"{flag} {path}: below {parent}, which is a file"
            if not os.access(parent, os.W_OK | os.X_OK):
                return f"{flag} {path}: {parent} is not writable"
            return None
    return None


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    for flag, path in (("--json", args.json), ("--png", args.png)):
        msg = check_output_file(flag, path)
        if msg:
            print(f"lyapunov_synth: {msg}", file=sys.stderr)
            return EXIT_USAGE
    try:
        out, code = run(args)
    except ProblemError as exc:
        print(f"lyapunov_synth: {exc}", file=sys.stderr)
        return EXIT_USAGE
    try:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(out, indent=2) + "\n")
    except OSError as exc:
        print(f"lyapunov_synth: --json {args.json}: cannot write it ({exc.strerror or exc})", file=sys.stderr)
        return EXIT_USAGE
    # --quiet hides the progress, never the result
    print("\n".join(summary_lines(out) if not args.quiet else [out["verdict"]["text"]]))
    return code
