"""Bounds report: every bound method against the exact worst case, with pictures.

For one configuration (the gss-design flags), writes to --out:
  bounds.md / bounds.csv   table method x output: bound, exact, ratio
  bounds.json              the same numbers, machine-readable
  projection_xy.png, projection_xz.png, projection_lonlat.png
                           ellipsoid projections over a cloud of simulated steady states
                           (worst-case, constant-direction and random disturbances, |f| = q)
                           and the exact projected limit set (from its support function)

Usage: python -m tools.bounds_report --out DIR [--period-s 60 --alpha 1 ...] [--quick]
Every gss-design flag is accepted and passed through (see build/bin/gss-design --help).
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from pathlib import Path

import numpy as np
import scipy.linalg

from gsscommon import names
from gsscommon.model import OUTPUT_NAMES, OUTPUT_UNITS, exact_support, output_directions, run_design
from gsscommon.progress import progress

METHODS = ["discrete_default", "discrete_tight", "discrete_normalized", "discrete_scaled_trace",
           "discrete_paper", "continuous_eq28", "lyapunov_improved", "lyapunov_paper"]
PLOTTED = {  # method -> (colour, label); the paper's methods are far off-scale and omitted
    "discrete_default": ("tab:blue", "onboard default"),
    "discrete_scaled_trace": ("tab:orange", "scaled trace"),
    "lyapunov_improved": ("tab:purple", "Lyapunov (improved)"),
}


def values(block: dict) -> np.ndarray:
    return np.array(block["position_km"] + block["velocity_kmps"] +
                    [block["longitude_deg"], block["latitude_deg"], block["radius_km"]])


def sub_interval_maps(a: np.ndarray, period: float, sub: int) -> np.ndarray:
    """G_j = e^{A(T - s_{j+1})} (int_0^h e^{As} ds) B for piecewise-constant accelerations."""
    h = period / sub
    big = np.zeros((12, 12))
    big[:6, :6] = a * h
    big[:6, 6:] = np.eye(6) * h
    gamma_h = scipy.linalg.expm(big)[:6, 6:]
    return np.array([scipy.linalg.expm(a * (period - h * (j + 1))) @ gamma_h[:, 3:] for j in range(sub)])


def simulate_cloud(phi, g_sub, q, n_steps, worst_dirs, n_const, n_random, rng):
    """Final states of the sampled loop after n_steps under three disturbance families.
    worst_dirs maps a plane name to the directions whose worst case is simulated."""
    points = {"constant direction": [], "random": []}
    worst = {plane: [] for plane in worst_dirs}
    flat_dirs = [(plane, l) for plane, ls in worst_dirs.items() for l in ls]
    total = len(flat_dirs) + n_const + n_random
    done = 0
    phi_t = phi.T
    for plane, l in flat_dirs:
        m = np.empty((n_steps, 6))
        m[-1] = l
        for k in range(n_steps - 1, 0, -1):
            m[k - 1] = phi_t @ m[k]
        z = np.zeros(6)
        for k in range(n_steps):
            u = np.einsum("jrc,r->jc", g_sub, m[k])  # G_j^T m_k
            f = q * u / np.maximum(np.linalg.norm(u, axis=1, keepdims=True), 1e-300)
            z = phi @ z + np.einsum("jrc,jc->r", g_sub, f)
        worst[plane].append(z)
        done += 1
        progress("simulating disturbances", done, total)
    g_total = g_sub.sum(axis=0)
    for _ in range(n_const):
        f = rng.normal(size=3)
        w = g_total @ (q * f / np.linalg.norm(f))
        z = np.zeros(6)
        for _k in range(n_steps):
            z = phi @ z + w
        points["constant direction"].append(z)
        done += 1
        progress("simulating disturbances", done, total)
    for _ in range(n_random):
        f = rng.normal(size=(n_steps, g_sub.shape[0], 3))
        f = q * f / np.linalg.norm(f, axis=2, keepdims=True)
        w = np.einsum("jrc,kjc->kr", g_sub, f)
        z = np.zeros(6)
        for k in range(n_steps):
            z = phi @ z + w[k]
        points["random"].append(z)
        done += 1
        progress("simulating disturbances", done, total)
    return {k: np.array(v) for k, v in points.items()}, {k: np.array(v) for k, v in worst.items()}


def ellipse(shape: np.ndarray, p: np.ndarray, n: int = 361) -> np.ndarray:
    """Boundary of the projection of E(0, shape) by the 2 x 6 map p."""
    h2 = p @ shape @ p.T
    t = np.linspace(0.0, 2.0 * math.pi, n)
    return (np.linalg.cholesky(h2) @ np.vstack([np.cos(t), np.sin(t)])).T


def exact_projection(a, phi, period, q, p, n_dirs):
    """Boundary of the exact projected limit set: intersection of its support half-planes."""
    ang = np.linspace(0.0, 2.0 * math.pi, n_dirs, endpoint=False)
    dirs2 = np.vstack([np.cos(ang), np.sin(ang)]).T
    h = exact_support(a, phi, period, q, dirs2 @ p)
    # Vertices of the polygon cut by consecutive support lines d_i . x = h_i.
    pts = []
    for i in range(n_dirs):
        j = (i + 1) % n_dirs
        m = np.vstack([dirs2[i], dirs2[j]])
        pts.append(np.linalg.solve(m, [h[i], h[j]]))
    pts.append(pts[0])
    return np.array(pts)


def plot_limits(exact_poly: np.ndarray) -> float:
    """Half-width of the (square) plot: the exact set's largest extent on either axis, + 35 %."""
    return float(1.35 * np.max(np.abs(exact_poly)))


def tight_box(design: dict, outputs: list[str]) -> tuple[float, float]:
    """The direction-tight family's half-widths along the plane's two outputs."""
    tight = design["bounds"]["methods"]["discrete_tight"]
    keys = {"x": ("position_km", 0), "y": ("position_km", 1), "z": ("position_km", 2),
            "longitude": ("longitude_deg", None), "latitude": ("latitude_deg", None)}

    def half(name):
        key, i = keys[name]
        return float(tight[key] if i is None else tight[key][i])
    return half(outputs[0]), half(outputs[1])


def plot_projection(path, title, labels, p, design, cloud, exact_poly):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.0, 8.0))
    methods = design["bounds"]["methods"]
    lim = plot_limits(exact_poly)
    for name, (colour, label) in PLOTTED.items():
        e = ellipse(np.array(methods[name]["shape"]), p)
        if name == "discrete_default":
            label = f"onboard (rule {design['bounds']['onboard_method']})"
        extent = float(np.max(np.abs(e)))
        if extent > lim:  # say so rather than leave a curve the frame cuts off unexplained
            label += f" (reaches {extent:.3g}: off the frame)"
        ax.plot(e[:, 0], e[:, 1], color=colour, lw=1.6, label=label)
    # The direction-tight family bounds each output separately: along this plane's two outputs it
    # gives two intervals, i.e. a box (drawn as one); its per-output ellipses are not a 2-D bound.
    hx, hy = tight_box(design, labels["tight"])
    ax.plot([-hx, hx, hx, -hx, -hx], [-hy, -hy, hy, hy, -hy], color="tab:green", lw=1.0, ls="--",
            label="direction-tight intervals (one per output: a box)")
    ax.plot(exact_poly[:, 0], exact_poly[:, 1], color="black", lw=1.2, label="exact limit set")
    styles = {"worst case": ("tab:red", "x", 30), "constant direction": ("tab:gray", ".", 12),
              "random": ("tab:olive", ".", 6)}
    for fam, pts in cloud.items():
        if len(pts):
            xy = pts @ p.T
            colour, marker, size = styles[fam]
            ax.scatter(xy[:, 0], xy[:, 1], s=size, c=colour, marker=marker, label=f"simulated: {fam}", zorder=3)
    # Frame the exact set (the Lyapunov ellipse may be clipped: its size is in the table), with
    # equal scales on both axes (both in km, or both in deg): an ellipse looks as long as it is.
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(labels["x"])
    ax.set_ylabel(labels["y"])
    ax.set_title(title, fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=2, framealpha=0.9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def ratio_text(r: float) -> str:
    """A bound's ratio to the exact worst case: 3 digits, but never a rounded "1x" for a ratio
    below 1 (an unsound bound) or just above it (shown to 6 digits)."""
    if r < 1.0:
        return f"{r:.6f}x, BELOW THE EXACT WORST CASE"
    return f"{r:.6f}x" if r < 1.001 else f"{r:.3g}x"


def write_tables(out: Path, design: dict) -> list[dict]:
    b = design["bounds"]
    exact = values(b["exact"])
    rows = []
    for name in METHODS:
        v = values(b["methods"][name])
        for k, oname in enumerate(OUTPUT_NAMES):
            rows.append({"method": name, "output": oname, "unit": OUTPUT_UNITS[k], "bound": v[k],
                         "exact": exact[k], "ratio": v[k] / exact[k]})
    with open(out / "bounds.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    cfg = design["config"]
    lines = [
        "# Steady-state error bounds",
        "",
        f"Configuration: lambda = {cfg['lambda_deg']} deg, S = {cfg['s_per_s']} 1/s, tau = {cfg['tau_s']} s, "
        f"alpha = {cfg['alpha']}, T = {cfg['period_s']} s, q = {cfg['q_kmps2']} km/s^2 (the bounds cover "
        f"q_eff = {b['q_eff_kmps2']:.4g} km/s^2: gss-design's flight init); "
        f"onboard rule: `{b['onboard_method']}`. A SIL run's onboard box is the flight's for that run's period, "
        "navigation errors and fix age (its report.md gives it), so it differs from these figures.",
        "",
        "Half-widths of the guaranteed steady-state set along each output, and their ratio to the",
        "exact worst case of the sampled loop (support function of its limit set, by quadrature,",
        f"estimated relative accuracy {b['exact_rel_accuracy']:.1e}). Ratio >= 1 means sound; closer",
        "to 1 is tighter. `continuous_eq28` and the Lyapunov methods are the paper's continuous-time",
        "analyses (eq. 28 with a 6-D disturbance ball; eqs. 29-41).",
        "",
        "| method | " + " | ".join(f"{n} ({u})" for n, u in zip(OUTPUT_NAMES, OUTPUT_UNITS, strict=True)) + " |",
        "|---|" + "---|" * len(OUTPUT_NAMES),
        "| exact | " + " | ".join(f"{x:.4g}" for x in exact) + " |",
    ]
    for name in METHODS:
        v = values(b["methods"][name])
        lines.append(f"| {name} | " + " | ".join(f"{x:.4g} ({ratio_text(x / e)})" for x, e in zip(v, exact, strict=True))
                     + " |")
    (out / "bounds.md").write_text("\n".join(lines) + "\n")
    (out / "bounds.json").write_text(json.dumps({"config": cfg, "q_eff_kmps2": b["q_eff_kmps2"],
                                                 "onboard_method": b["onboard_method"], "rows": rows}, indent=1))
    return rows


def plot_projections(out: Path, design: dict, quick: bool, rng) -> None:
    """The steady-state set's exact projections on three planes, with the onboard bounds and
    simulated states (worst case per direction, constant and random disturbances)."""
    cfg = design["config"]
    a = np.array(design["model"]["A"])
    phi = np.array(design["discrete"]["Phi"])
    period = cfg["period_s"]
    q = design["bounds"]["q_eff_kmps2"]
    rho = design["discrete"]["spectral_radius"]
    n_steps = int(math.ceil(30.0 / -math.log(rho)))  # e^-30: at the steady state
    g_sub = sub_interval_maps(a, period, 8)
    ls = output_directions(cfg["lambda_deg"])
    planes = {
        "xy": (np.vstack([ls[0], ls[1]]), {"x": "x - x_S (km)", "y": "y - y_S (km)", "tight": ["x", "y"]}),
        "xz": (np.vstack([ls[0], ls[2]]), {"x": "x - x_S (km)", "y": "z (km)", "tight": ["x", "z"]}),
        "lonlat": (np.vstack([ls[6], ls[7]]), {"x": "longitude error (deg)", "y": "latitude error (deg)",
                                               "tight": ["longitude", "latitude"]}),
    }
    n_worst = 8 if quick else 24
    angles = np.linspace(0.0, 2.0 * math.pi, n_worst, endpoint=False)
    worst_dirs = {key: [math.cos(t) * p[0] + math.sin(t) * p[1] for t in angles]
                  for key, (p, _) in planes.items()}
    cloud, worst = simulate_cloud(phi, g_sub, q, n_steps, worst_dirs, 40 if quick else 200,
                                  20 if quick else 100, rng)
    for i, (key, (p, labels)) in enumerate(planes.items()):
        progress("exact projected limit sets", i, len(planes))
        poly = exact_projection(a, phi, period, q, p, 36 if quick else 120)
        plot_projection(out / f"projection_{key}.png",
                        f"Steady-state set, {key} projection (T = {period:g} s, alpha = {cfg['alpha']:g})",
                        labels, p, design, {"worst case": worst[key], **cloud}, poly)
    progress("exact projected limit sets", len(planes), len(planes))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tools.bounds_report", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", required=True, help="output directory (created)")
    parser.add_argument("--quick", action="store_true", help="fewer simulated trajectories and directions")
    parser.add_argument("--seed", type=int, default=1, help="random seed of the disturbance cloud [1]")
    design_flags = [p["flag"] for p in names.params()]  # every flight parameter (gss_params.h)
    for p in names.params():
        parser.add_argument(f"--{p['flag']}", dest=p["flag"].replace("-", "_"),
                            help=f"passed to gss-design: {p['help']}" + (f" ({p['unit']})" if p["unit"] else ""))
    args = parser.parse_args(argv)
    flags = []
    for flag in design_flags:
        val = getattr(args, flag.replace("-", "_"))
        if val is not None:
            flags += [f"--{flag}", val]
    try:
        design = run_design(*flags)
    except (RuntimeError, FileNotFoundError) as exc:
        print(f"bounds_report: {exc}", file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = write_tables(out, design)

    plot_projections(out, design, args.quick, np.random.default_rng(args.seed))
    worst = max(r["ratio"] for r in rows if r["method"] == "discrete_default" and r["unit"] != "km/s")
    print(f"bounds_report: wrote {out}/bounds.md, bounds.csv, bounds.json and 3 projections; "
          f"onboard default within {worst:.3f}x of the exact worst case on positions and geography")
    return 0


if __name__ == "__main__":
    from gsscommon.cli import guarded

    sys.exit(guarded("python -m tools.bounds_report", main))
