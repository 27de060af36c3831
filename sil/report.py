"""SIL outputs: trajectory.csv, summary.json, plots and a short report."""
from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import scipy.linalg

from gsscommon import names
from gsscommon.model import sampled_loop
from sil import lcm_layout

# The C side's names (gss-design --names): one source, no copies to drift.
OUT_NAMES = names.names()["outputs"]
MODE_NAMES = names.names()["modes"]
DEG_FLAGS = names.names()["degraded_flags"]


class Recorder:
    """Per-step records of a run (preallocated; a fault may end it early). The node's telemetry
    is kept encoded and decoded in blocks of CHUNK steps with a numpy structured dtype (its
    layout read from sil/lcm/gss_telemetry_t.lcm), so that a step costs a copy, not a decode:
    the runner records while the node computes the next step. Call finish() before reading."""

    CHUNK = 2048

    def __init__(self, n: int, r_station, telemetry_fingerprint: bytes):
        self.r_station = np.asarray(r_station, dtype=float)
        self.fingerprint = telemetry_fingerprint  # a message with another is not a telemetry_t
        self.n = 0
        self.t = np.zeros(n)
        self.r = np.zeros((n, 3))
        self.v = np.zeros((n, 3))
        self.u = np.zeros((n, 3))
        self.f = np.zeros((n, 3))
        self.z = np.zeros((n, 6))
        self.level = np.full(n, np.nan)
        self.center = np.full((n, 9), np.nan)  # NaN: no telemetry that step
        self.half = np.full((n, 9), np.nan)
        self.tight = np.full((n, 9), np.nan)
        self.box = np.zeros(9)
        self.box_tight = np.zeros(9)
        self.saturated = np.zeros(n, dtype=bool)
        self.status = np.full(n, -1, dtype=int)      # -1: no reply this step
        self.lyap = np.zeros(n)
        self.mode = np.full(n, -1, dtype=int)        # -1: no reply this step
        self.degraded = np.zeros(n, dtype=int)
        self.guaranteed = np.zeros(n, dtype=bool)     # the flight reported its set as guaranteed
        self.fix_level = np.full(n, -1.0)             # the self-check's level of the fix (-1: none)
        self.q_used = np.full(n, np.nan)              # the disturbance bound the set covered
        self.q_eff = 0.0  # q_eff, q and the thrust limit the flight flew (its last telemetry)
        self.q = math.nan
        self.umax = math.nan
        self.last_tel = None  # the last telemetry (a numpy record): the node's counters
        self._layout = lcm_layout.layout("telemetry_t")
        self._raw = bytearray(self.CHUNK * self._layout.size)
        self._raw_steps = []

    def add(self, k, t, r, v, u, f, cmd, tel_data):
        """Step k's record: cmd is the decoded command (a dict, None: no reply), tel_data the
        node's encoded telemetry (None: none)."""
        self.t[k] = t
        self.r[k] = r
        self.v[k] = v
        self.u[k] = u
        self.f[k] = f
        self.n = k + 1
        size = self._layout.size
        if cmd is None or tel_data is None or len(tel_data) != size or tel_data[:8] != self.fingerprint:
            return  # no reply (or not a telemetry_t): the actuator held the last command
        self.mode[k] = cmd["mode"]
        self.degraded[k] = cmd["degraded"]
        self.saturated[k] = bool(cmd["saturated"])
        self.status[k] = cmd["status"]
        j = len(self._raw_steps)
        self._raw[j * size:(j + 1) * size] = tel_data
        self._raw_steps.append(k)
        if j + 1 == self.CHUNK:
            self._decode()

    def _decode(self) -> None:
        m = len(self._raw_steps)
        if m == 0:
            return
        tel = np.frombuffer(self._raw, dtype=self._layout.dtype, count=m)
        ks = np.array(self._raw_steps)
        self._raw_steps = []
        self.center[ks] = tel["center"]
        self.half[ks] = tel["half_width"]
        self.tight[ks] = tel["tight_half_width"]
        self.lyap[ks] = tel["lyapunov_value"]
        self.guaranteed[ks] = tel["bound_valid"] != 0
        self.fix_level[ks] = tel["fix_level"]
        self.q_used[ks] = tel["q_used_kmps2"]
        # The true deviation against the onboard ellipsoid, where it is guaranteed:
        # level = (z - c)^T H^-1 (z - c), all of the block's systems solved at once.
        valid = (tel["bound_valid"] != 0) & (tel["half_width"][:, 0] > 0)
        if np.any(valid):
            kv = ks[valid]
            z = np.concatenate([self.r[kv] - self.r_station, self.v[kv]], axis=1)
            d = z - tel["center_z"][valid]
            h = tel["shape"][valid].reshape(-1, 6, 6)
            try:
                x = np.linalg.solve(h, d[..., None])[..., 0]
                self.level[kv] = np.einsum("ij,ij->i", d, x)
            except np.linalg.LinAlgError:  # a singular shape in the block: one at a time
                for i, kk in enumerate(kv):
                    try:
                        self.level[kk] = float(d[i] @ np.linalg.solve(h[i], d[i]))
                    except np.linalg.LinAlgError:
                        self.level[kk] = np.inf
        last = tel[-1].copy()
        self.box = np.array(last["box_half_width"], dtype=float)
        self.box_tight = np.array(last["box_tight_half_width"], dtype=float)
        self.q_eff = float(last["q_effective_kmps2"])
        self.q = float(last["q_kmps2"])
        self.umax = float(last["umax_kmps2"])
        self.last_tel = last

    def finish(self) -> None:
        """Decode what is buffered and fill the deviation z (idempotent)."""
        self._decode()
        n = self.n
        self.z[:n, :3] = self.r[:n] - self.r_station
        self.z[:n, 3:] = self.v[:n]

    @property
    def counters(self) -> dict:
        """The node's counters in its last telemetry (cumulative since its start)."""
        tel = self.last_tel
        if tel is None:
            return {}
        out = {name: int(tel[name]) for name in (
            "malformed", "corrupt", "duplicates", "stale", "gaps", "invalid_fixes", "stale_fixes",
            "outside_fixes", "time_rejects", "propagated_cycles", "saturated_steps", "mode_changes",
            "inconsistent_fixes", "region_drops", "q_raises", "q_lowers")}
        out["mode_entries"] = {name: int(x) for name, x in zip(MODE_NAMES, tel["mode_entries"], strict=True)}
        out["status_counts"] = {names.status_name(i): int(n) for i, n in enumerate(tel["status_counts"]) if n}
        return out

    def trimmed(self, name):
        return getattr(self, name)[: self.n]


def forces_text(f: dict) -> str:
    """The force model in words, e.g. "EGM96 4x4, Sun and Moon (JPL DE421), SRP (C_R 1.3, A/m 0.02 m^2/kg)"."""
    parts = [f"EGM96 {f['gravity_degree']}x{f['gravity_order']}" if f["gravity_degree"] else "central gravity"]
    bodies = [name for name in ("sun", "moon") if f[name]]
    if bodies:
        src = "JPL DE421" if f["ephemeris"] == "de421" else "analytic series"
        parts.append(" and ".join(b.capitalize() for b in bodies) + f" ({src})")
    if f["srp"]:
        parts.append(f"SRP (C_R {f['cr']:g}, A/m {f['area_to_mass_m2pkg']:g} m^2/kg, conical shadow)")
    return ", ".join(parts)


def geographic_errors(r: np.ndarray, lambda_deg: float):
    """Exact (not linearized) longitude and latitude errors in degrees, radius error in km."""
    lon = np.degrees(np.arctan2(r[:, 1], r[:, 0])) - lambda_deg
    lon = (lon + 180.0) % 360.0 - 180.0
    rad = np.linalg.norm(r, axis=1)
    lat = np.degrees(np.arcsin(r[:, 2] / rad))
    return lon, lat, rad


def linear_prediction(sc, alpha, rec):
    """Linear sampled-loop prediction Z_k = Phi^k Z_0, and the same loop driven by the recorded
    disturbance f (held over each period), which explains the residual."""
    c = sc.control
    a, phi = sampled_loop(c.lambda_deg, c.s_per_s, c.tau_s, alpha, c.period_s)
    big = np.zeros((12, 12))
    big[:6, :6] = a * c.period_s
    big[:6, 6:] = np.eye(6) * c.period_s
    gamma_b = scipy.linalg.expm(big)[:6, 9:]
    n = rec.n
    z_lin = np.zeros((n, 6))
    z_drv = np.zeros((n, 6))
    z_lin[0] = z_drv[0] = rec.z[0]
    for k in range(1, n):
        z_lin[k] = phi @ z_lin[k - 1]
        z_drv[k] = phi @ z_drv[k - 1] + gamma_b @ rec.f[k - 1]
    return z_lin, z_drv


def fault_summary(injected: dict, rec: Recorder) -> dict:
    """Each injected fault and how it was handled, from the runner's log and the node's counters."""
    if not injected:
        return {}
    f = injected["faults"]
    c = rec.counters
    starts = injected.get("node_starts", 1)
    return {
        "drop": {"injected": f["drop"]["injected"],
                 "handled": "no state reached the node; the actuator held the last command and the node "
                            "propagated its bound over the missed step (node gaps counter, last node instance: "
                            f"{c.get('gaps', 0)})"},
        "duplicate": {"injected": f["duplicate"]["injected"],
                      "handled": "answered with the cached command, not run twice (node duplicates counter, "
                                 f"last node instance: {c.get('duplicates', 0)})"},
        "corrupt": {"injected": f["corrupt"]["injected"], "accepted_by_node": f["corrupt"]["accepted_by_node"],
                    "handled": "rejected by the CRC check or the decoder (node corrupt + malformed counters, last "
                               f"node instance: {c.get('corrupt', 0)} + {c.get('malformed', 0)}); the step "
                               "then runs as a drop"},
        "delay": {"injected": f["delay"]["injected"],
                  "handled": "delivered late within the step; the lockstep waited (reply timeout)"},
        "reorder": {"injected": f["reorder"]["injected"],
                    "handled": "the held-back message arrived after the next one: counted stale by the node "
                               f"(last node instance: {c.get('stale', 0)}) and ignored; its step ran as a drop"},
        "invalid": {"injected": f["invalid"]["injected"],
                    "handled": "the node flew the command of its propagated estimate (DEGRADED, propagated; "
                               f"node propagated_cycles, last node instance: {c.get('propagated_cycles', 0)}) "
                               "with the bound inflated for the command error"},
        "restart": {"injected": f["restart"]["injected"], "node_starts": starts,
                    "handled": "the new node starts in SAFE (zero thrust), re-initializes its bound from the "
                               "next valid fixes and returns to NOMINAL"},
    }


def assumed_bound(sc, rec: Recorder) -> tuple[str, float]:
    """The bound the flight's guarantee assumes of the f this runner measures, by name and value,
    from the flight's telemetry: for the paper's law f is the plant's acceleration beyond the
    linear model (the linearization error included, which q_eff covers), so q_eff; for the box
    law f is the onboard model's residual, bounded by q itself (q_eff's other terms cover the
    linearization about the reference and the navigation)."""
    q = rec.q if math.isfinite(rec.q) else 0.0  # no telemetry: nothing was assumed
    return ("q", q) if sc.control.law == "box" else ("q_eff", rec.q_eff)


TRAJECTORY_HEADER = ("t_s,x_km,y_km,z_km,vx_kmps,vy_kmps,vz_kmps,ux_kmps2,uy_kmps2,uz_kmps2,"
                     "f_norm_kmps2,lon_err_deg,lat_err_deg,lon_bound_deg,lat_bound_deg,ellipsoid_level,mode,guaranteed")


def save_trajectory(out: Path, rec: Recorder, lon, lat, fnorm, level) -> None:
    """trajectory.csv. mode: the flight mode of the step's reply (0 NOMINAL, 1 DEGRADED, 2 SAFE,
    -1 no reply); guaranteed: 1 on the steps whose telemetry reports a guaranteed bound."""
    t, r, v, u = (rec.trimmed(x) for x in ("t", "r", "v", "u"))
    data = np.column_stack([t, r, v, u, fnorm, lon, lat, rec.trimmed("half")[:, 6], rec.trimmed("half")[:, 7], level,
                            rec.trimmed("mode"), np.isfinite(level).astype(float)])
    np.savetxt(out / "trajectory.csv", data, delimiter=",", header=TRAJECTORY_HEADER, comments="", fmt="%.12g")


def interval_check(rec: Recorder, plant, lon, lat, rad, valid) -> tuple[dict, dict, np.ndarray]:
    """Every reported interval against the true outputs (the geographic ones exact, not
    linearized): |g - c| <= h on guaranteed steps, for the single ellipsoid and the tight family.
    1e-9 relative is the rounding of the reported numbers (the flight inflates its shapes for its
    own). Returns (steps outside, the largest use of each output's interval) per family and the
    mask of the steps outside an interval of either family."""
    outside_intervals = {"single": 0, "tight": 0}
    max_interval_use = {"single": None, "tight": None}
    mask = np.zeros(rec.n, dtype=bool)
    if rec.n and np.any(valid):
        z = rec.trimmed("z")
        true_out = np.column_stack([z[:, :6], lon, lat, rad - np.linalg.norm(plant.r_station)])[valid]
        dev = np.abs(true_out - rec.trimmed("center")[valid])
        for fam, name in (("single", "half"), ("tight", "tight")):
            use = dev / rec.trimmed(name)[valid]
            out_fam = np.any(use > 1.0 + 1e-9, axis=1)
            outside_intervals[fam] = int(np.sum(out_fam))
            mask[np.flatnonzero(valid)[out_fam]] = True
            max_interval_use[fam] = {o: float(x) for o, x in zip(OUT_NAMES, use.max(axis=0), strict=True)}
    return outside_intervals, max_interval_use, mask


def self_check_figures(rec: Recorder, level, valid, outside_mask) -> dict:
    """The guarantee's own monitoring against the truth: the steps whose set was reported as
    guaranteed while the truth was outside it (the ellipsoid or an interval; the run is then not
    certified), and what the flight's self-check did (gss_flight.h, "Self-check")."""
    bad = valid & ((level > 1.0) | outside_mask) if rec.n else np.zeros(0, dtype=bool)
    idx = np.flatnonzero(bad)
    deg = rec.trimmed("degraded")
    fl = rec.trimmed("fix_level")
    checked = fl >= 0
    q_used = rec.trimmed("q_used")
    inconsistent = (deg & DEG_FLAGS.get("inconsistent", 0)) != 0
    return {
        "steps_outside_guaranteed_set": int(bad.sum()),
        "first_step_outside_guaranteed_set": int(idx[0]) if idx.size else None,
        "last_step_outside_guaranteed_set": int(idx[-1]) if idx.size else None,
        "self_check": {
            "checked_fixes": int(checked.sum()),
            "inconsistent_steps": int(inconsistent.sum()),
            "first_inconsistent_step": int(np.argmax(inconsistent)) if inconsistent.any() else None,
            "max_fix_level": float(fl[checked].max()) if checked.any() else None,
            "max_q_used_kmps2": float(np.nanmax(q_used)) if np.isfinite(q_used).any() else None,
            "adapted_steps": int(np.sum((deg & DEG_FLAGS.get("adapted", 0)) != 0)),
            "ceiling_steps": int(np.sum((deg & DEG_FLAGS.get("ceiling", 0)) != 0)),
        },
    }


def motion_figures(sc, rec: Recorder, lon, lat, dv) -> dict:
    """The run's length, speed, deviations and dV."""
    n, period = rec.n, sc.control.period_s
    xnorm = np.linalg.norm(rec.trimmed("z")[:, :3], axis=1)

    def at_all(x):
        return float(x) if n else None

    return {
        "max_position_error_km": at_all(xnorm.max() if n else 0.0),
        "final_position_error_km": at_all(xnorm[-1] if n else 0.0),
        "max_longitude_error_deg": at_all(np.max(np.abs(lon)) if n else 0.0),
        "max_latitude_error_deg": at_all(np.max(np.abs(lat)) if n else 0.0),
        "delta_v_mps": float(dv[-1]) if n else 0.0,
        "delta_v_mps_per_year": float(dv[-1] / (n * period) * 365.25 * 86400.0) if n else 0.0,
        "saturated_steps": int(np.sum(rec.trimmed("saturated"))),
    }


def bound_figures(sc, rec: Recorder, plant, lon, lat, rad, fnorm, level) -> dict:
    """The guarantee against the truth: the box, q and what the bound assumes, the steps outside."""
    n = rec.n
    q = rec.q if math.isfinite(rec.q) else None  # what the flight flew (its telemetry; None: no reply)
    q_name, q_assumed = assumed_bound(sc, rec)
    valid = np.isfinite(level)
    f_ok_so_far = np.cumprod(fnorm <= q_assumed) > 0 if n else np.zeros(0, dtype=bool)
    outside = int(np.sum(level[valid] > 1.0))
    above = fnorm > q_assumed
    outside_intervals, max_interval_use, outside_mask = interval_check(rec, plant, lon, lat, rad, valid)
    return {
        **self_check_figures(rec, level, valid, outside_mask),
        "guaranteed_box": {name: float(x) for name, x in zip(OUT_NAMES, rec.box, strict=True)},
        "guaranteed_box_tight": {name: float(x) for name, x in zip(OUT_NAMES, rec.box_tight, strict=True)},
        "q_kmps2": q,
        "q_effective_kmps2": rec.q_eff,
        "max_f_kmps2": float(fnorm.max()) if n else None,
        "q_assumed_kmps2": q_assumed,
        "q_assumed_name": q_name,
        "steps_with_f_above_bound": int(np.sum(above)),
        "first_step_f_above_bound": int(np.argmax(above)) if np.any(above) else None,
        "max_ellipsoid_level": float(np.max(level[valid])) if np.any(valid) else None,
        "outside_onboard_ellipsoid": outside,
        "outside_onboard_ellipsoid_while_f_within_bound": int(np.sum((level > 1.0) & valid & f_ok_so_far)),
        "guaranteed_steps": int(np.sum(valid)),
        "bound": {"guaranteed_steps": int(np.sum(valid)), "steps": n,
                  "true_state_outside_guaranteed_bound": outside,
                  "true_state_outside_guaranteed_intervals": outside_intervals,
                  "max_interval_use": max_interval_use,
                  "explanation": "the true deviation is tested against the onboard ellipsoid only on steps "
                                 "whose telemetry says the bound is guaranteed (mode-aware)"},
    }


def rig_facts(sc, rec: Recorder, errors, plant, node_status, injected: dict) -> dict:
    """How the run went on the rig: the node, the plant, the transport, faults and modes."""
    mode = rec.trimmed("mode")
    deg = rec.trimmed("degraded")
    modes = {name: int(np.sum(mode == i)) for i, name in enumerate(MODE_NAMES)}
    modes["no_reply"] = int(np.sum(mode < 0))
    return {
        "node_counters": rec.counters,
        "node_exit_status": node_status,
        "plant_rhs_evaluations": plant.evaluations,
        "plant_mode": plant.mode,
        "transport": injected.get("transport"),
        "flight_node": injected.get("flight_node", "host"),  # "pil": on the emulated board
        # "onboard": designed at the node's start; "ground": gss-design's blob loaded (its CRC-32)
        "design": injected.get("design", {"made": "onboard"}),
        "forces": dataclasses.asdict(sc.forces),  # what the flight software is told
        "truth": dataclasses.asdict(sc.truth),    # what the plant does apart from it ([truth])
        "wall_split_s": injected.get("wall_split_s"),
        "errors": errors,
        "crashes": injected.get("crashes", 0),
        "nonfinite_commands": injected.get("nonfinite_commands", 0),
        "faults": fault_summary(injected, rec),
        "modes": modes,
        "degraded_flags": {name: int(np.sum((deg & bit) != 0)) for name, bit in DEG_FLAGS.items()},
    }


def add_linear_prediction(out: Path, sc, alpha, rec: Recorder, summary: dict) -> None:
    """Without perturbations the SIL is compared with the linear sampled loop (plot and figures)."""
    t, z = rec.trimmed("t"), rec.trimmed("z")
    z_lin, z_drv = linear_prediction(sc, alpha, rec)
    res = np.linalg.norm(z[:, :3] - z_lin[:, :3], axis=1)
    unexplained = np.linalg.norm(z[:, :3] - z_drv[:, :3], axis=1)
    summary["linear_prediction"] = {
        "max_residual_km": float(res.max()),
        "max_residual_after_linearization_error_km": float(unexplained.max()),
        "explanation": "residual = nonlinear SIL - linear sampled loop; the second figure is the "
                       "residual left after driving the linear loop with the recorded linearization "
                       "error f (held over each period)",
    }
    plot_linear(out, t, z, z_lin, z_drv)


def add_pil(out: Path, summary: dict, pil_summary: dict, period: float) -> None:
    from sil import pil
    summary["pil"] = pil_summary
    plotted = pil.plot(out, pil_summary, period)
    if plotted and "plots" in summary:
        summary["plots"]["pil_instructions"] = {"file": plotted, "what": "instructions per stepped state "
                                                                         "message on the board, by mode"}


def add_analyses(out: Path, sc, alpha, rec: Recorder, summary: dict, geo, dv, fnorm) -> None:
    """The law's economy review (box law), the linear loop's prediction (no perturbations), the
    plots; a run of more than one step."""
    t, r, v, u, z = (rec.trimmed(x) for x in ("t", "r", "v", "u", "z"))
    lon, lat = geo
    level = rec.trimmed("level")
    if sc.control.law == "box":
        summary.update(economy(sc, u, lon, lat, rec, np.isfinite(level), summary["delta_v_mps_per_year"]))
        plot_economy(out, sc, t, r, v, u, lon, lat, rec, np.isfinite(level), dv, summary)  # (its "complete")
    pf = sc.plant_forces
    if pf.gravity_degree == 0 and not (pf.sun or pf.moon or pf.srp):
        add_linear_prediction(out, sc, alpha, rec, summary)
    summary["plots"] = plot_run(out, sc, t, z, u, lon, lat, rec, dv, fnorm, level)


def write_outputs(out: Path, sc, alpha, rec: Recorder, errors, wall_s, plant, node_status,
                  injected: dict | None = None, final_out: Path | None = None) -> dict:
    """The run's outputs into out (final_out: the folder's name once the run swaps it in)."""
    rec.finish()
    injected = injected or {}
    n = rec.n
    r, u, f = (rec.trimmed(x) for x in ("r", "u", "f"))
    period = sc.control.period_s
    lon, lat, rad = geographic_errors(r, sc.control.lambda_deg) if n else (np.zeros(0),) * 3
    fnorm = np.linalg.norm(f, axis=1)
    level = rec.trimmed("level")
    save_trajectory(out, rec, lon, lat, fnorm, level)
    dv = np.cumsum(np.linalg.norm(u, axis=1) * period) * 1000.0
    planned = injected.get("steps_planned", n)
    summary = {
        "scenario": sc.name, "description": sc.description, "thrust_inhibited": bool(sc.control.zero_thrust),
        "alpha": alpha, "out": str(final_out if final_out is not None else out),
        "complete": n == planned and not errors, "interrupted": injected.get("interrupted"),
        "steps": n, "steps_planned": planned, "scenario_duration_days": sc.duration_days,
        "simulated_s": float(n * period), "wall_s": wall_s,
        "throughput_sim_s_per_wall_s": float(n * period / wall_s) if wall_s > 0 else None, "period_s": period,
        **motion_figures(sc, rec, lon, lat, dv),
        **bound_figures(sc, rec, plant, lon, lat, rad, fnorm, level),
        **rig_facts(sc, rec, errors, plant, node_status, injected),
    }
    if sc.control.zero_thrust:
        summary["note"] = ("free drift: the thrusters were inhibited, so the flight software flew no law "
                           "and reported no guaranteed bound")
    if n > 1:
        add_analyses(out, sc, alpha, rec, summary, (lon, lat), dv, fnorm)
    if injected.get("pil"):
        add_pil(out, summary, injected["pil"], period)
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    write_report(out, summary)
    return summary


# ---- box keeping: the economy review (docs/economy.md) ---------------------------------------

def synchronous_elements(t, r, v, theta0: float, lambda_deg: float, r_s: float):
    """Eccentricity and inclination vectors of Greenwich states (Hill's linear theory about the
    station at radius r_s, the same formulas as fsw/include/internal/gss_sk.h)."""
    from gsscommon.model import RATE_RADPS as eps
    rho2 = r[:, 0] ** 2 + r[:, 1] ** 2
    rho = np.sqrt(rho2)
    rn = np.linalg.norm(r, axis=1)
    lam = np.arctan2(r[:, 1], r[:, 0])
    lam_dot = (r[:, 0] * v[:, 1] - r[:, 1] * v[:, 0]) / rho2
    rho_dot = (r[:, 0] * v[:, 0] + r[:, 1] * v[:, 1]) / rho
    dr = rho - r_s
    c1 = r_s * lam_dot + 2.0 * eps * dr
    e1 = -(dr - 2.0 * c1 / eps) / r_s
    e2 = -rho_dot / (eps * r_s)
    u = theta0 + eps * t + lam
    su, cu = np.sin(u), np.cos(u)
    ecc = np.column_stack([cu * e1 - su * e2, su * e1 + cu * e2])
    inc = np.column_stack([su * v[:, 2] / (eps * rn) - cu * r[:, 2] / rn,
                           -(cu * v[:, 2] / (eps * rn) + su * r[:, 2] / rn)])
    return ecc, inc


def economy(sc, u, lon, lat, rec, valid, dv_year: float) -> dict:
    """Delta-V (the summary's, dv_year) against the physical minimum over the same span, per
    axis, and the box flown and guaranteed."""
    from sil.sk_minimum import minimum
    days = float(len(u) * sc.control.period_s / 86400.0)
    mini = minimum(sc.control.lambda_deg, sc.epoch, max(days, 1.0), cr=sc.plant_forces.cr,
                   area_to_mass_m2pkg=sc.plant_forces.area_to_mass_m2pkg, ephemeris=sc.plant_forces.ephemeris)
    lam = math.radians(sc.control.lambda_deg)
    radial, east = np.array([math.cos(lam), math.sin(lam), 0.0]), np.array([-math.sin(lam), math.cos(lam), 0.0])
    per_year = 1e3 * 365.25 * 86400.0 / len(u)  # sum of |u| (km/s^2) over the steps -> m/s per year
    axes = {"radial": float(np.sum(np.abs(u @ radial)) * per_year), "east": float(np.sum(np.abs(u @ east)) * per_year),
            "north": float(np.sum(np.abs(u[:, 2])) * per_year)}
    center, half = rec.trimmed("center"), rec.trimmed("half")
    g = {}
    for name, k in (("longitude", 6), ("latitude", 7)):
        if np.any(valid):
            g[name] = {"guaranteed_deg": float(np.max(np.abs(center[valid, k]) + half[valid, k])),
                       "reference_excursion_deg": float(np.max(np.abs(center[valid, k]))),
                       "residual_half_width_deg": float(np.max(half[valid, k]))}
    return {
        "law": "box",
        "box_allocated_deg": {"longitude": sc.control.box_lon_deg, "latitude": sc.control.box_lat_deg},
        "guaranteed_box_deg": {k: x["guaranteed_deg"] for k, x in g.items()},
        "guaranteed_box_parts": g,
        "inside_allocated_box": bool(np.max(np.abs(lon)) <= sc.control.box_lon_deg and
                                     np.max(np.abs(lat)) <= sc.control.box_lat_deg),
        "delta_v_axes_mps_per_year": axes,
        "delta_v_min_mps_per_year": mini["delta_v_min_mps_per_year"],
        "delta_v_min": {k: mini[k] for k in ("days", "north_south_mps_per_year", "east_west_mps_per_year",
                                             "inclination_change_deg", "longitude_acceleration_deg_per_day2",
                                             "eccentricity_circle_radius", "method")},
        "delta_v_ratio": dv_year / mini["delta_v_min_mps_per_year"],
        "max_thrust_kmps2": float(np.max(np.linalg.norm(u, axis=1))),
        "thrust_limit_kmps2": rec.umax if math.isfinite(rec.umax) else None,
    }


def plot_economy(out, sc, t, r, v, u, lon, lat, rec, valid, dv, eco) -> None:
    """cumulative dV against the minimum; the longitude-latitude trace with the allocated and the
    guaranteed box; the eccentricity and inclination vectors; thrust per axis."""
    from gsscommon.model import R_S_KM
    from sil.plant import Frame
    plt = _plt()
    days = t / 86400.0
    fig, axes = plt.subplots(2, 2, figsize=(12, 9))
    ax = axes[0, 0]
    ax.plot(days, dv, color="tab:orange", label=f"flown ({eco['delta_v_mps_per_year']:.2f} m/s per year)")
    ax.plot(days, eco["delta_v_min_mps_per_year"] * days / 365.25, color="black", ls="--",
            label=f"physical minimum ({eco['delta_v_min_mps_per_year']:.2f} m/s per year)")
    ax.set_xlabel("time (days)")
    ax.set_ylabel("cumulative dV (m/s)")
    ax.set_title(f"dV: {eco['delta_v_ratio']:.3f} x the minimum"
                 + ("" if eco.get("complete", True) else " (over the steps done only)"))
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    ax = axes[0, 1]
    ax.plot(lon, lat, color="black", lw=0.3, label="true (SIL)")
    bl, bb = sc.control.box_lon_deg, sc.control.box_lat_deg
    ax.plot([-bl, bl, bl, -bl, -bl], [-bb, -bb, bb, bb, -bb], color="tab:red", label="allocated box")
    gb = eco["guaranteed_box_deg"]
    if gb:
        gl, gt = gb["longitude"], gb["latitude"]
        ax.plot([-gl, gl, gl, -gl, -gl], [-gt, -gt, gt, gt, -gt], color="tab:blue", ls="--",
                label="guaranteed (reference + residual bound)")
    ax.set_xlabel("longitude - station (deg)")
    ax.set_ylabel("latitude (deg)")
    span = days[-1] + (days[1] - days[0] if len(days) > 1 else 0.0)
    flown = "the year" if span >= 365.0 else f"{span:.1f} days"
    ax.set_title(f"{flown} in the box" + ("" if eco.get("complete", True) else " (INCOMPLETE run)"))
    ax.set_aspect("equal")
    ax.legend(fontsize=8, loc="upper right")
    ax.grid(True, alpha=0.3)
    frame = Frame.at(sc.epoch)
    ecc, inc = synchronous_elements(t, r, v, frame.theta0, sc.control.lambda_deg, R_S_KM)
    step = max(len(t) // 5000, 1)
    ax = axes[1, 0]
    ax.plot(np.degrees(inc[::step, 0]), np.degrees(inc[::step, 1]), color="tab:green", lw=0.5, label="inclination (deg)")
    ax.plot(ecc[::step, 0] * 100.0, ecc[::step, 1] * 100.0, color="tab:purple", lw=0.5,
            label="eccentricity (x 100)")
    ax.set_xlabel("x component")
    ax.set_ylabel("y component")
    ax.set_title("inclination and eccentricity vectors (osculating)")
    ax.set_aspect("equal")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    ax = axes[1, 1]
    lam = math.radians(sc.control.lambda_deg)
    for vec, name in ((np.array([math.cos(lam), math.sin(lam), 0.0]), "radial"),
                      (np.array([-math.sin(lam), math.cos(lam), 0.0]), "east"), (np.array([0.0, 0.0, 1.0]), "north")):
        ax.plot(days, (u @ vec) * 1e3, lw=0.4, label=name)
    if eco["thrust_limit_kmps2"] is not None:
        ax.axhline(eco["thrust_limit_kmps2"] * 1e3, color="tab:red", ls=":", label="thrust limit (flown)")
        ax.axhline(-eco["thrust_limit_kmps2"] * 1e3, color="tab:red", ls=":")
    ax.set_xlabel("time (days)")
    ax.set_ylabel("command (m/s^2)")
    ax.set_title("thrust per axis")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    fig.suptitle(f"{sc.name}: station keeping at {sc.control.lambda_deg:g} deg E")
    fig.tight_layout()
    fig.savefig(out / "economy.png", dpi=110)
    plt.close(fig)


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_run(out, sc, t, z, u, lon, lat, rec, dv, fnorm, level):
    plt = _plt()
    th = t / 3600.0
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5))
    for i, lab in enumerate(["z1 = x - x_S", "z2 = y - y_S", "z3 = z - z_S"]):
        axes[0, 0].plot(th, z[:, i], label=lab)
    axes[0, 0].set_ylabel("km")
    axes[0, 0].set_title("Fig. 1 analogue: position deviations")
    for i, lab in enumerate(["z4", "z5", "z6"]):
        axes[0, 1].plot(th, z[:, 3 + i] * 1000.0, label=lab)
    axes[0, 1].set_ylabel("m/s")
    axes[0, 1].set_title("Fig. 2 analogue: velocity deviations")
    # log axes: zeros (the start at the station, no thrust) are left out rather than floored,
    # so that they do not set the axis
    zz, uu = np.sum(z * z, axis=1), np.sum(u * u, axis=1)
    axes[1, 0].semilogy(th, np.where(zz > 0, zz, np.nan))
    axes[1, 0].set_ylabel("|Z|^2 (km^2 + (km/s)^2)")
    axes[1, 0].set_title("Fig. 3 analogue: ||Z||^2")
    if np.any(uu > 0):
        axes[1, 1].semilogy(th, np.where(uu > 0, uu, np.nan))
    else:
        axes[1, 1].text(0.5, 0.5, "no thrust in this run", ha="center", va="center", transform=axes[1, 1].transAxes)
    axes[1, 1].set_ylabel("|U|^2 (km/s^2)^2")
    axes[1, 1].set_title("Fig. 4 analogue: ||U||^2")
    for ax in axes.flat:
        ax.set_xlabel("time (h)")
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    axes[0, 1].legend(fontsize=8)
    title = f"{sc.name}: " + ("free drift (thrusters inhibited, no law flown)" if sc.control.zero_thrust else
                              "deviation from the station under the box law" if sc.control.law == "box" else
                              "closed-loop transient")
    fig.suptitle(title)
    transient = {"title": title, "z2_ylim": [float(x) for x in axes[1, 0].get_ylim()],
                 "u2_ylim": [float(x) for x in axes[1, 1].get_ylim()] if np.any(uu > 0) else None}
    fig.tight_layout()
    fig.savefig(out / "transient.png", dpi=110)
    plt.close(fig)

    meta = geographic_plot_data(t, lon, lat, rec.trimmed("mode"), np.isfinite(level), rec.trimmed("center"),
                                rec.trimmed("half"), rec.trimmed("tight"), rec.box, sorted(sc.faults.restart_node_at_steps))
    plot_geographic(out, sc, t, lon, lat, rec, fnorm, level, meta)
    mode = rec.trimmed("mode")
    if np.any(mode != 0):  # a mode timeline whenever the run left NOMINAL
        fig, axes = plt.subplots(2, 1, figsize=(10, 5.5), sharex=True)
        axes[0].step(th, mode, where="post", color="tab:blue", lw=0.8)
        axes[0].set_yticks([-1, 0, 1, 2], ["no reply", "NOMINAL", "DEGRADED", "SAFE"])
        axes[0].set_title(f"{sc.name}: flight mode per step")
        axes[0].grid(True, alpha=0.3)
        axes[1].semilogy(th, np.where(np.isfinite(level) & (level > 0), level, np.nan), color="black", lw=0.8,
                         label="(Z - c)^T H^-1 (Z - c) on guaranteed steps")
        axes[1].axhline(1.0, color="tab:red", ls=":", label="bound (1)")
        axes[1].set_xlabel("time (h)")
        axes[1].set_ylabel("ellipsoid level")
        axes[1].grid(True, alpha=0.3)
        axes[1].legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(out / "modes.png", dpi=110)
        plt.close(fig)

    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(th, dv, color="tab:orange")
    ax.set_xlabel("time (h)")
    ax.set_ylabel("cumulative dV (m/s)")
    ax.set_title(f"{sc.name}: dV used")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "delta_v.png", dpi=110)
    plt.close(fig)
    return {"geographic_bounds": meta, "transient": transient}


def intervals(mask: np.ndarray, t: np.ndarray, period: float) -> list[list[float]]:
    """[start, end] times (h) of the runs of True in mask (each step covers [t_k, t_k + T])."""
    out = []
    m = np.concatenate([[False], np.asarray(mask, dtype=bool), [False]])
    edges = np.flatnonzero(m[1:] != m[:-1])
    for i0, i1 in zip(edges[::2], edges[1::2], strict=True):
        out.append([float(t[i0] / 3600.0), float((t[i1 - 1] + period) / 3600.0)])
    return out


def geographic_plot_data(t, lon, lat, mode, guaranteed, center, half, tight, box, restarts) -> dict:
    """What geographic_bounds.png shows, as data (summary.json "plots"; the tests check it): the
    y-limits (deg) contain every true error and the steady-state box; the bounds are drawn on
    guaranteed steps only (NaN elsewhere: a reset shows as a gap and a fresh start, not as a
    spike); shaded intervals are the steps without a guarantee, in SAFE, and without a reply."""
    n = len(t)
    period = float(t[1] - t[0]) if n > 1 else 1.0
    out = {"restarts_h": [float(t[k] / 3600.0) for k in restarts if k < n]}
    for name, err, k in (("longitude", lon, 6), ("latitude", lat, 7)):
        g = np.asarray(guaranteed, dtype=bool) & np.isfinite(half[:, k])
        extent = float(np.max(np.abs(center[g, k]) + half[g, k])) if np.any(g) else 0.0
        top = max(float(np.max(np.abs(err))) if n else 0.0, float(box[k]), 1e-12)
        top = max(top, min(extent, 3.0 * top))  # the bound too, unless a reset's growth would flatten the rest
        out[name] = {"ylim_deg": [-1.08 * top, 1.08 * top],
                     "max_abs_true_deg": float(np.max(np.abs(err))) if n else 0.0,
                     "bound_steps": int(np.sum(g)),
                     # the onboard interval's largest extent on guaranteed steps (beyond the limits: clipped)
                     "max_bound_extent_deg": extent if np.any(g) else None,
                     "outside_steps": int(np.sum(g & (np.abs(err - center[:, k]) > half[:, k] * (1 + 1e-9))))}
    g_all = np.asarray(guaranteed, dtype=bool)
    out["shaded_h"] = {"not_guaranteed": intervals(~g_all, t, period),
                       "degraded_guaranteed": intervals(g_all & (np.asarray(mode) == 1), t, period),
                       "safe": intervals(np.asarray(mode) == 2, t, period),
                       "no_reply": intervals(np.asarray(mode) < 0, t, period)}
    return out


def matplotlib_ticker():
    import matplotlib.ticker
    return matplotlib.ticker


def symlog_ticks(thresh: float, top: float) -> list[float]:
    """0, +-the linear threshold (the box) and the decades beyond it up to top: no labels that
    collide near 0 (symlog's default locator puts several there)."""
    ticks = [0.0, thresh]
    k = math.floor(math.log10(thresh)) + 1
    while 10.0 ** k < top and len(ticks) < 12:
        if 10.0 ** k > 2.0 * thresh:
            ticks.append(10.0 ** k)
        k += 1
    return sorted([-x for x in ticks if x > 0] + ticks)


def plot_level_and_f(ax_level, ax_f, sc, rec, th, level, fnorm) -> None:
    """The ellipsoid level on guaranteed steps (> 1: outside) and |f| against the bound's assumption."""
    guaranteed = np.isfinite(level)
    ax_level.semilogy(th, np.where(guaranteed, level, np.nan), color="black", lw=0.8,
                      label="ellipsoid level on guaranteed steps")
    bad = guaranteed & (level > 1.0)
    ax_level.plot(th[bad], level[bad], "o", color="tab:red", ms=2.5, label=f"outside ({int(bad.sum())} steps)")
    ax_level.axhline(1.0, color="tab:red", ls=":", lw=0.8)
    ax_level.set_ylabel("(Z-c)' H^-1 (Z-c)")
    ax_level.legend(fontsize=7, loc="lower right")
    ax_level.grid(True, alpha=0.3)
    qname, qa = assumed_bound(sc, rec)
    ax_f.semilogy(th, np.where(fnorm > 0, fnorm, np.nan), color="tab:purple", lw=0.8,
                  label="|f| (the acceleration the bound's model does not know)")
    ax_f.axhline(qa, color="tab:red", ls=":", label=f"{qname} (the bound's assumption)")
    above = fnorm > qa
    if np.any(above):
        ax_f.plot(th[above], fnorm[above], "o", color="tab:red", ms=2, label=f"above ({int(above.sum())} steps)")
    ax_f.set_ylabel("km/s^2")
    ax_f.set_xlabel("time (h)")
    ax_f.grid(True, alpha=0.3)
    ax_f.legend(fontsize=7, loc="lower right")


def plot_geographic(out, sc, t, lon, lat, rec, fnorm, level, meta) -> None:
    """geographic_bounds.png: the true longitude and latitude errors against the onboard bounds
    (on guaranteed steps), the ellipsoid level (> 1: outside) and |f| against q."""
    plt = _plt()
    from matplotlib.collections import PolyCollection
    th = t / 3600.0
    center, half, tight = rec.trimmed("center"), rec.trimmed("half"), rec.trimmed("tight")
    guaranteed = np.isfinite(level)
    fig, axes = plt.subplots(4, 1, figsize=(10, 11.5), sharex=True,
                             gridspec_kw={"height_ratios": [3, 3, 1.6, 1.6]})

    def shade(ax, first):
        kinds = (("not_guaranteed", "0.8", 0.45, "no guarantee reported (outside the region, SAFE, no reply)"),
                 ("degraded_guaranteed", "gold", 0.3, "DEGRADED, still guaranteed (bound propagated or inflated)"),
                 ("safe", "tab:orange", 0.5, "SAFE (ticks)"), ("no_reply", "tab:red", 0.5, "no reply (ticks)"))
        for kind, color, alpha, lab in kinds:
            spans = meta["shaded_h"][kind]
            if spans:  # one artist for all of a kind's spans (hundreds of axvspans took seconds to draw)
                ax.add_collection(PolyCollection([[(a, 0.0), (b, 0.0), (b, 1.0), (a, 1.0)] for a, b in spans],
                                                 transform=ax.get_xaxis_transform(), facecolors=color,
                                                 alpha=alpha, linewidths=0), autolim=False)
            if kind in ("safe", "no_reply") and spans:  # a step is under a pixel wide: ticks show it
                ax.plot([a for a, _ in spans], [0.03 if kind == "safe" else 0.08] * len(spans), "|", color=color,
                        ms=9, mew=1.5, transform=ax.get_xaxis_transform())
            if first and spans:
                ax.axvspan(np.nan, np.nan, color=color, alpha=alpha, lw=0, label=lab)
        for i, r in enumerate(meta["restarts_h"]):
            ax.axvline(r, color="tab:red", lw=1.0, ls="-.", label="node restart" if first and i == 0 else None)

    for row, (ax, name, err, k) in enumerate(((axes[0], "longitude", lon, 6), (axes[1], "latitude", lat, 7))):
        shade(ax, row == 0)
        g = guaranteed & np.isfinite(half[:, k])
        lo = np.where(g, center[:, k] - half[:, k], np.nan)
        hi = np.where(g, center[:, k] + half[:, k], np.nan)
        ax.fill_between(th, lo, hi, color="tab:blue", alpha=0.25, lw=0, label="onboard bound (guaranteed steps)")
        ax.plot(th, np.where(g, center[:, k] + tight[:, k], np.nan), color="tab:green", lw=0.7, ls="--",
                label="onboard tight bound (per output)")
        ax.plot(th, np.where(g, center[:, k] - tight[:, k], np.nan), color="tab:green", lw=0.7, ls="--")
        ax.plot(th, err, color="black", lw=1.0, label="true (SIL)")
        outside = g & (np.abs(err - center[:, k]) > half[:, k] * (1 + 1e-9))
        ax.plot(th[outside], err[outside], "o", color="tab:red", ms=2.5,
                label="true outside the onboard interval" if row == 0 else None)
        ax.axhline(rec.box[k], color="tab:red", lw=0.8, ls=":",
                   label="steady-state box (after the transient; a gap or restart re-grows the bound)")
        ax.axhline(-rec.box[k], color="tab:red", lw=0.8, ls=":")
        m = meta[name]
        ax.set_ylim(*m["ylim_deg"])
        # linear within the steady box's size, logarithmic beyond: the transient and the box both readable
        thresh = max(float(rec.box[k]), 1e-9)
        ax.set_yscale("symlog", linthresh=thresh, linscale=1.5)
        ax.set_yticks(symlog_ticks(thresh, m["ylim_deg"][1]))
        ax.yaxis.set_major_formatter(matplotlib_ticker().FormatStrFormatter("%.2g"))
        ax.yaxis.set_minor_locator(matplotlib_ticker().NullLocator())
        ax.set_ylabel(f"{name} error (deg)\nlinear within the box, log beyond", fontsize=8)
        ax.set_title(f"{name}: {m['outside_steps']} guaranteed steps outside the onboard interval", fontsize=9)
        ax.grid(True, alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, fontsize=7, loc="upper center", ncol=3, bbox_to_anchor=(0.5, 0.965))
    plot_level_and_f(axes[2], axes[3], sc, rec, th, level, fnorm)
    shade(axes[2], False)
    fig.suptitle(f"{sc.name}: true longitude / latitude errors against the onboard guaranteed bounds")
    fig.tight_layout(rect=(0, 0, 1, 0.925))
    fig.savefig(out / "geographic_bounds.png", dpi=110)
    plt.close(fig)


def plot_linear(out, t, z, z_lin, z_drv):
    plt = _plt()
    th = t / 3600.0
    fig, ax = plt.subplots(figsize=(9, 4.5))
    ax.semilogy(th, np.maximum(np.linalg.norm(z[:, :3] - z_lin[:, :3], axis=1), 1e-12),
                label="|X_SIL - X_linear|")
    ax.semilogy(th, np.maximum(np.linalg.norm(z[:, :3] - z_drv[:, :3], axis=1), 1e-12),
                label="after driving the linear loop with the recorded linearization error")
    ax.set_xlabel("time (h)")
    ax.set_ylabel("km")
    ax.set_title("Nonlinear SIL vs the linear sampled-loop prediction")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "linear_residual.png", dpi=110)
    plt.close(fig)


def md_pairs(d: dict | None) -> str:
    """{"a": 1, "b": 2} as "a 1, b 2" (Markdown, not a Python repr)."""
    if not d:
        return "none"
    return ", ".join(f"{k.replace('_', ' ')} " + (f"({md_pairs(v)})" if isinstance(v, dict) else str(v))
                     for k, v in d.items())


def md_list(items: list) -> str:
    return "none" if not items else "; ".join(str(x) for x in items)


def md_num(x, fmt: str = ".3g") -> str:
    return "n/a" if x is None else format(x, fmt)


def design_line(s: dict) -> str:
    """Where the flight software's design came from."""
    d = s.get("design") or {"made": "onboard"}
    if d.get("made") == "ground":
        return (f"* Design made on the ground: gss-design exported it ({d['file']}, {d['bytes']} bytes, CRC-32 "
                f"{d['crc32']}) and the flight software loaded it (gss_flight_design_load) instead of designing.")
    return "* Design made on board at the node's start (gss_flight_init)."


def incomplete_line(s: dict) -> list[str]:
    if s.get("complete", True):
        return []
    why = f"stopped by {s['interrupted']}" if s.get("interrupted") else "ended by an error"
    return [f"**INCOMPLETE**: {s['steps']} of {s.get('steps_planned', s['steps'])} steps ({why}); every "
            f"figure below covers the steps done only.", ""]


def _nav_truth_text(nav: dict) -> str:
    """[truth.navigation] in words, "" when it is today's (uniform within the told bound)."""
    biased = any(nav.get("bias_pos_km", [0])) or any(nav.get("bias_vel_kmps", [0]))
    if not nav or (nav.get("model") == "uniform" and nav.get("scale") == 1.0 and not biased
                   and not nav.get("correlation_time_s")):
        return ""
    corr = f", correlated over {nav['correlation_time_s']:g} s" if nav.get("correlation_time_s") else ""
    return f"navigation errors {nav['model']} x{nav['scale']:g} of the told bound{corr}" + (", biased" if biased else "")


def truth_text(t: dict | None) -> str:
    """The [truth] entries that differ from what the flight software is told, in words."""
    if not t:
        return ""
    extra = t.get("extra_accel_rtn_kmps2", [0.0, 0.0, 0.0])
    parts = [f"the plant's forces {forces_text(t['forces'])}" if t.get("forces") else "",
             f"an extra {md_num(extra[0])}, {md_num(extra[1])}, {md_num(extra[2])} km/s^2 (radial, along-track, "
             f"cross-track)" if any(extra) else "",
             f"a random-walk acceleration {md_num(t['random_walk_kmps2_per_sqrt_s'])} km/s^2/sqrt(s)"
             if t.get("random_walk_kmps2_per_sqrt_s") else "",
             f"{len(t['impulse_t_s'])} impulses" if t.get("impulse_t_s") else "",
             f"thrust executed x{t['thrust_scale']:g}, turned {t['thrust_pointing_deg']:g} deg"
             if t.get("thrust_scale", 1.0) != 1.0 or t.get("thrust_pointing_deg", 0.0) else "",
             _nav_truth_text(t.get("navigation") or {})]
    return "; ".join(p for p in parts if p)


def self_check_lines(s: dict) -> list[str]:
    """What the truth did apart from the flight's knowledge, and the self-check's verdicts."""
    sc = s.get("self_check")
    if sc is None:
        return []
    tt = truth_text(s.get("truth"))
    out = [f"* Truth apart from the flight's knowledge ([truth]): {tt}." if tt else
           "* Truth: as the flight software is told (no [truth] entry).",
           f"* Self-check: {sc['checked_fixes']} fixes tested against the claimed set, "
           f"{s['node_counters'].get('inconsistent_fixes', 0) if s.get('node_counters') else 0} inconsistent "
           f"(claim withdrawn, bound restarted"
           + (f", first at step {sc['first_inconsistent_step']}" if sc.get('first_inconsistent_step') is not None else "")
           + f"); largest fix level {md_num(sc['max_fix_level'])}; q raised {s['node_counters'].get('q_raises', 0)}, "
             f"lowered {s['node_counters'].get('q_lowers', 0)} times (largest q used "
             f"{md_num(sc['max_q_used_kmps2'])} km/s^2; {sc['adapted_steps']} steps adapted, {sc['ceiling_steps']} "
             f"at a falsified ceiling)." if s.get("node_counters") else "* Self-check: no telemetry.",
           f"* Steps where the truth was outside a set reported as guaranteed: "
           f"**{s['steps_outside_guaranteed_set']}**"
           + (f" (steps {s['first_step_outside_guaranteed_set']} to {s['last_step_outside_guaranteed_set']}): "
              f"NOT CERTIFIED (sil.run exits 1)" if s["steps_outside_guaranteed_set"] else "") + "."]
    return out


def violation_lines(s: dict, qname: str) -> list[str]:
    """BOUND VIOLATED, and whether the bound's own assumption had failed first."""
    if not s["outside_onboard_ellipsoid"]:
        return []
    why = (f"; the bound's assumption |f| <= {qname} failed first at step {s['first_step_f_above_bound']}, "
           f"so the 'guaranteed' figures below are the flight's claims, not guarantees"
           if s.get("first_step_f_above_bound") is not None else " although its assumption held: a defect of the bound")
    return [f"**BOUND VIOLATED**: the true state left the onboard ellipsoid on {s['outside_onboard_ellipsoid']} "
            f"steps the flight software reported as guaranteed" + why, ""]


def scope_text(s: dict) -> str:
    """The run's span when it is not the scenario's (--duration-days)."""
    sc_days = s.get("scenario_duration_days")
    planned_days = s.get("steps_planned", s["steps"]) * s["period_s"] / 86400
    if sc_days is None or abs(planned_days - sc_days) <= 0.5 * s["period_s"] / 86400:
        return ""
    return f" (This run: {planned_days:.3g} of the scenario's {sc_days:g} days, --duration-days.)"


def run_lines(s: dict) -> list[str]:
    """The run itself: its length and speed, the plant, the design, the motion, the dV."""
    return [
        f"* {s['steps']} steps of {s['period_s']:g} s ({s['simulated_s'] / 86400:.3g} days) in {s['wall_s']:.1f} s "
        f"wall ({s['throughput_sim_s_per_wall_s'] or 0:.0f}x real time).",
        f"* Plant: {'compiled' if s['plant_mode'] == 'fast' else 'reference (scipy DOP853)'}, {forces_text(s['forces'])}, "
        f"every force at every integrator stage; lockstep over LCM {s['transport']}.",
        design_line(s),
        f"* Max position deviation {s['max_position_error_km']:.4g} km, final {s['final_position_error_km']:.4g} km; "
        f"max longitude error {s['max_longitude_error_deg']:.3g} deg, latitude {s['max_latitude_error_deg']:.3g} deg.",
        f"* dV used {s['delta_v_mps']:.4g} m/s ({s['delta_v_mps_per_year']:.4g} m/s per year at this rate); "
        f"{s['saturated_steps']} saturated steps.",
    ]


def bound_lines(s: dict, qname: str) -> list[str]:
    """The guarantee: the box, the assumption on f, the truth against the sets, modes and counters."""
    box = s["guaranteed_box"]
    starts = s.get("faults", {}).get("restart", {}).get("node_starts", 1) if s.get("faults") else 1
    what = ("* Steady-state box of the law (not flown here: thrusters inhibited, nothing guaranteed): "
            if s.get("thrust_inhibited") else
            "* Guaranteed steady-state box of the error about the reference (onboard): " if s.get("law") == "box" else
            "* Guaranteed steady-state box (onboard): ")
    held = ("the assumption held up to step " + str(s['first_step_f_above_bound'])
            if s.get('first_step_f_above_bound') is not None else "it held throughout")
    q_eff = (f", q_eff = {md_num(s['q_effective_kmps2'])} with the navigation and linearization terms)."
             if qname == "q_eff" else ").")
    return [
        what + f"x {box['x']:.4g}, y {box['y']:.4g}, z {box['z']:.4g} km; "
        f"longitude {box['longitude']:.3g} deg, latitude {box['latitude']:.3g} deg, radius {box['radius']:.4g} km.",
        f"* Unmodelled acceleration: max |f| = {md_num(s['max_f_kmps2'])} km/s^2 against {qname} = "
        f"{md_num(s['q_assumed_kmps2'])} ({s['steps_with_f_above_bound']} steps above {qname}; the flight's q = "
        f"{md_num(s['q_kmps2'])}" + q_eff,
        f"* True state outside the onboard ellipsoid: {s['outside_onboard_ellipsoid']} of "
        f"{s['guaranteed_steps']} guaranteed steps; {s['outside_onboard_ellipsoid_while_f_within_bound']} of them while "
        f"|f| <= {qname} had held on every step so far ({held}); max level {md_num(s['max_ellipsoid_level'], '.4g')}.",
        f"* True state outside a guaranteed interval (true longitude, latitude, radius; single ellipsoid / "
        f"tight family): {s['bound']['true_state_outside_guaranteed_intervals']['single']} / "
        f"{s['bound']['true_state_outside_guaranteed_intervals']['tight']} steps.",
        f"* Modes (steps): {md_pairs(s['modes'])}; degraded flags: {md_pairs(s['degraded_flags'])}; bound "
        f"guaranteed on {s['guaranteed_steps']} steps.",
        f"* Node counters{f' (the last of {starts} node instances: each restart resets them)' if starts > 1 else ''}: "
        f"{md_pairs(s['node_counters'])}. Errors: {md_list(s['errors'])}; crashes {s['crashes']}, "
        f"non-finite commands {s['nonfinite_commands']}.",
    ]


def box_law_lines(s: dict) -> list[str]:
    """The box law's economy: dV against the minimum, the allocated and guaranteed boxes."""
    if s.get("law") != "box":
        return []
    gb = s["guaranteed_box_deg"]
    return [
        f"* Box law: dV {s['delta_v_mps_per_year']:.2f} m/s per year against the physical minimum "
        f"{s['delta_v_min_mps_per_year']:.2f} (north-south {s['delta_v_min']['north_south_mps_per_year']:.2f} + "
        f"east-west {s['delta_v_min']['east_west_mps_per_year']:.2f}): **{s['delta_v_ratio']:.3f} x**; per axis "
        + ", ".join(f"{k} {x:.2f}" for k, x in s["delta_v_axes_mps_per_year"].items()) + " m/s per year.",
        f"* Allocated box +-{s['box_allocated_deg']['longitude']:g} deg x +-{s['box_allocated_deg']['latitude']:g} "
        f"deg; true state inside it all the run: {'yes' if s['inside_allocated_box'] else 'NO'}; guaranteed box "
        f"(reference's excursion + residual bound): longitude {gb.get('longitude', float('nan')):.4f}, "
        f"latitude {gb.get('latitude', float('nan')):.4f} deg.",
        f"* Largest command {s['max_thrust_kmps2']:.3g} km/s^2 (limit flown {md_num(s['thrust_limit_kmps2'])}).",
    ]


def other_lines(s: dict) -> list[str]:
    """Injected faults, the linear prediction, notes, the plots."""
    lines = []
    if s["faults"]:
        lines.append("* Injected faults: " + "; ".join(
            f"{k} {v['injected']}" for k, v in s["faults"].items()) + " (summary.json says how each was handled).")
    if "linear_prediction" in s:
        lp = s["linear_prediction"]
        lines.append(f"* Linear prediction: max residual {lp['max_residual_km']:.4g} km, "
                     f"{lp['max_residual_after_linearization_error_km']:.3g} km after accounting for the "
                     f"recorded linearization error (linear_residual.png).")
    if "note" in s:
        lines.append(f"* Note: {s['note']}.")
    lines += ["", "Plots: transient.png (Figs. 1-4 analogues), geographic_bounds.png, delta_v.png"
              + (", economy.png (dV against the minimum, the box, e and i vectors, thrust per axis)"
                 if s.get("law") == "box" else "")
              + (", modes.png (mode per step, ellipsoid level)." if s["modes"]["nominal"] != s["steps"] else ".")]
    if s.get("pil"):
        from sil import pil
        lines += pil.report_lines(s["pil"])
    return lines


def write_report(out: Path, s: dict) -> None:
    if s["steps"] == 0:
        (out / "report.md").write_text("\n".join([f"# SIL run: {s['scenario']} (alpha = {s['alpha']:g})", "",
                                                  *incomplete_line(s),
                                                  f"No step completed. Errors: {md_list(s['errors'])}."]) + "\n")
        return
    qname = s.get("q_assumed_name", "q_eff")  # what the flight's bound assumes of |f|
    about = (s["description"] + scope_text(s)).strip()
    lines = [f"# {'PIL' if s.get('flight_node') == 'pil' else 'SIL'} run: {s['scenario']} (alpha = {s['alpha']:g})",
             "", *incomplete_line(s), *violation_lines(s, qname), *([about, ""] if about else []),
             *run_lines(s), *bound_lines(s, qname), *self_check_lines(s), *box_law_lines(s), *other_lines(s)]
    (out / "report.md").write_text("\n".join(lines) + "\n")


def write_sweep(out: Path, sc, summaries, final_out: Path | None = None, interrupted: str | None = None) -> None:
    # (a cell's pipe is escaped: "|X|" would split the row)
    days = summaries[0]["steps_planned"] * sc.control.period_s / 86400.0 if summaries else 0.0
    scope = f" ({days:.3g} of the scenario's {sc.duration_days:g} days each, --duration-days)" \
        if summaries and abs(days - sc.duration_days) > 0.5 * sc.control.period_s / 86400.0 else ""
    lines = [f"# SIL sweep: {sc.name}", "", f"One run per alpha{scope}; \"final\" is at the end of each run.", "",
             "| alpha | max \\|X\\| km | final \\|X\\| km | dV m/s | errors |", "|---|---|---|---|---|"]
    for s in summaries:
        lines.append(f"| {s['alpha']:g} | {md_num(s['max_position_error_km'], '.4g')} | {md_num(s['final_position_error_km'], '.4g')} | "
                     f"{s['delta_v_mps']:.4g} | {len(s['errors'])} |")
    (out / "report.md").write_text("\n".join(lines) + "\n")
    complete = len(summaries) == len(sc.control.alphas) and all(s["complete"] for s in summaries)
    if not complete:
        why = f", stopped by {interrupted}" if interrupted else ""
        lines[1:1] = ["", f"**INCOMPLETE**: {len(summaries)} of {len(sc.control.alphas)} runs{why}; "
                      f"{sum(not s['complete'] for s in summaries)} of those cut short."]
        (out / "report.md").write_text("\n".join(lines) + "\n")
    (out / "summary.json").write_text(json.dumps({"scenario": sc.name, "complete": complete,
                                                  "interrupted": None if complete else interrupted,
                                                  "runs_planned": len(sc.control.alphas), "runs": summaries},
                                                 indent=1))
    plot_sweep(out, sc, summaries)


def plot_sweep(out: Path, sc, summaries) -> None:
    """alpha_sweep.png: each alpha's |X|, and each minus the one nearest alpha = 1."""
    plt = _plt()
    fig, axes = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    runs = []
    for s in summaries:
        if s["steps"] < 1:
            continue
        data = np.loadtxt(out / f"alpha_{s['alpha']:g}" / "trajectory.csv", delimiter=",", skiprows=1, ndmin=2)
        runs.append((s["alpha"], data[:, 0] / 3600.0, np.linalg.norm(data[:, 1:4] - _station(sc), axis=1)))
    # the curves nearly coincide: the lower panel shows each minus the one nearest alpha = 1
    ref = min(runs, key=lambda r: abs(r[0] - 1.0)) if runs else None
    for alpha, th, x in runs:
        axes[0].plot(th, x, label=f"alpha = {alpha:g}")
        m = min(len(x), len(ref[2]))
        axes[1].plot(th[:m], (x[:m] - ref[2][:m]) * 1000.0, label=f"alpha = {alpha:g}")
    axes[0].set_ylabel("|X| (km)")
    axes[0].set_title(f"{sc.name}: position deviation for each alpha")
    if ref is not None:
        axes[1].set_ylabel(f"|X| - |X|(alpha = {ref[0]:g}) (m)")
    axes[1].set_xlabel("time (h)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "alpha_sweep.png", dpi=110)
    plt.close(fig)


def _station(sc):
    from gsscommon.model import R_S_KM

    lam = math.radians(sc.control.lambda_deg)
    return R_S_KM * np.array([math.cos(lam), math.sin(lam), 0.0])
