"""Condor-E, the example of seed 002: planar motion in polar coordinates with drag, eq. (8).

    d xi/dt = r w^2 - a / r^2 - c xi V       xi: radial speed, m/s
    d r/dt  = xi                             r: distance from the Earth's centre, m
    d V/dt  = -a xi / (V r^2) - c V^2        V: speed, m/s
    d w/dt  = -2 xi w / r - c V w            w: angular rate of the radius vector, rad/s

a = g0 R^2 with g0 = 9.81 m/s^2 and R = 6371 km (the paper's values). c multiplies V^2 to give
an acceleration, so its unit is 1/m; the paper calls it "eccentricity" and gives no number.
It is the drag factor c = rho Cd A / (2 m) (drag acceleration = c V^2), estimated here for the
paper's orbit (Table 2: perigee 500.9 km, apogee 523.8 km, mass 1150 kg):
    rho = 5.215e-13 kg/m^3  US Standard Atmosphere 1976 at 500 km (moderate solar activity;
                            the density varies about tenfold over the solar cycle)
    Cd  = 2.2               the usual free-molecular value for a compact satellite
    A   = 10 m^2            assumed mean cross-section (bus plus the 6 m SAR reflector seen
                            at a slant; not published)
giving c = 5.0e-15 1/m (drag 3.3e-7 m/s^2 at 8.1 km/s). `--c` overrides it and the report
sweeps it from 0 to 1e-6 1/m.

Uncontrolled factors (the paper): omega = (xi0, r0, V0, w0), uniform on
0.15..0.25 m/s, 6870000..6874000 m, 8100..8150 m/s, 0.0010..0.0012 rad/s; the state starts at
omega. Nondimensionalization by the mid-range values (0.2 m/s, 6872000 m, 8125 m/s,
0.0011 rad/s); 1300 s sampled every 14 s (N = 93).
"""
from __future__ import annotations

import numpy as np

from tools.lyapunov_synth.problem import Factor, Problem

G0_MPS2 = 9.81
R_EARTH_M = 6371e3
A_M3PS2 = G0_MPS2 * R_EARTH_M**2

RHO_500KM_KGPM3 = 5.215e-13
CD = 2.2
AREA_M2 = 10.0
MASS_KG = 1150.0
C_DEFAULT_PER_M = RHO_500KM_KGPM3 * CD * AREA_M2 / (2.0 * MASS_KG)

X_BAR = (0.2, 6872000.0, 8125.0, 0.0011)
# The paper's eq. (9) order: a1..a4 squares, a5 xi r, a6 xi V, a7 xi w, a8 r V, a9 V w, a10 r w.
PAIRS = [(0, 0), (1, 1), (2, 2), (3, 3), (0, 1), (0, 2), (0, 3), (1, 2), (2, 3), (1, 3)]

# Published results, for comparison only (seed 002): the optimal a_p and rows 1 and 93 of
# Table 3 (t, xi m/s, r m, V m/s, w rad/s, v, dv/dt).
PAPER_COEFFICIENTS = [-0.0000063, -195.7087536, -38.6794681, -32.8748120, -6.0728048,
                      -16.1673917, -10.0431041, 151.9309402, -153.0559272, 275.4955036]
PAPER_TABLE3 = [
    (14.0, 0.1553, 6871606.0, 8124.308, 1.108042e-3, 7.506946, -4.5266e-04),
    (28.0, 0.2104, 6871608.0, 8124.305, 1.108041e-3, 7.500607, -4.5244e-04),
    (140.0, 0.6489, 6871660.0, 8124.251, 1.108025e-3, 7.450154, -4.4641e-04),
    (1302.0, 3.5431, 6874520.0, 8121.284, 1.107103e-3, 7.113071, -4.5691e-05),
]
PAPER_J_INITIAL = 93
PAPER_J_FINAL = 0


def rhs(c_per_m: float):
    def f(_t: float, x: np.ndarray, _omega: np.ndarray) -> np.ndarray:
        xi, r, v, w = x
        return np.array([r * w * w - A_M3PS2 / (r * r) - c_per_m * xi * v,
                         xi,
                         -A_M3PS2 * xi / (v * r * r) - c_per_m * v * v,
                         -2.0 * xi * w / r - c_per_m * v * w])
    return f


def problem(c_per_m: float = C_DEFAULT_PER_M, trajectories: int = 50, duration_s: float = 1300.0,
            dt_s: float = 14.0) -> Problem:
    if not np.isfinite(c_per_m) or c_per_m < 0.0:
        from tools.lyapunov_synth.problem import ProblemError
        raise ProblemError(f"condor: c must be finite and >= 0 (1/m), got {c_per_m!r}")
    return Problem(
        name="condor",
        state_names=["xi", "r", "V", "w"],
        state_units=["m/s", "m", "m/s", "rad/s"],
        rhs=rhs(c_per_m),
        initial_state=lambda omega: np.asarray(omega, dtype=float),
        factors=[Factor("xi0", 0.15, 0.25, "m/s"), Factor("r0", 6870000.0, 6874000.0, "m"),
                 Factor("V0", 8100.0, 8150.0, "m/s"), Factor("w0", 0.0010, 0.0012, "rad/s")],
        x_bar=X_BAR,
        duration_s=duration_s,
        dt_s=dt_s,
        trajectories=trajectories,
        pairs=PAIRS,
        extra={"c_per_m": c_per_m, "a_m3ps2": A_M3PS2, "g0_mps2": G0_MPS2, "R_m": R_EARTH_M,
               "c_model": {"rho_kgpm3": RHO_500KM_KGPM3, "Cd": CD, "area_m2": AREA_M2,
                           "mass_kg": MASS_KG}},
    )


def table3_run(prob: Problem) -> np.ndarray:
    """eq. (8) by sequential Euler (the paper's integrator) from Table 3's first row, at each of
    its rows: (rows, 4) states xi, r, V, w."""
    from tools.lyapunov_synth.problem import sequential_euler

    x0 = np.array(PAPER_TABLE3[0][1:5])
    idx = [int(round((r[0] - PAPER_TABLE3[0][0]) / prob.dt_s)) for r in PAPER_TABLE3]
    return sequential_euler(prob, x0, x0, prob.dt_s * np.arange(idx[-1] + 1))[idx]


def paper_checks(prob: Problem) -> dict:
    """The figures behind the comparison with the paper (all computed here, none typed in):
    * rounding_spread: how far Table 3's last row can move when its first row moves by half a
      unit of each printed digit (max over the 16 corners), per component;
    * table3_error: sequential Euler from the first row, minus the printed last row;
    * dop853_minus_euler: the adaptive solution minus the Euler one at the last row;
    * best_reordering_v_error: the paper's a_p under every assignment of the 4 squares and the
      6 cross terms to the monomials, the smallest max |v - v_printed| over Table 3's rows;
    * radial_accel_range_mps2: r w^2 - a / r^2 at t = 0 over the corners of the factor box;
    * drag_accel_mps2: c V^2 at the mid-range V."""
    import itertools

    import scipy.integrate

    from tools.lyapunov_synth.problem import sequential_euler

    rows = PAPER_TABLE3
    x0 = np.array(rows[0][1:5])
    half = np.array([0.5e-4, 0.5, 0.5e-3, 0.5e-9])
    steps = int(round((rows[-1][0] - rows[0][0]) / prob.dt_s))
    grid = prob.dt_s * np.arange(steps + 1)
    end = sequential_euler(prob, x0, x0, grid)[-1]
    spread = np.zeros(4)
    for signs in itertools.product((-1.0, 1.0), repeat=4):
        x = x0 + np.array(signs) * half
        spread = np.maximum(spread, np.abs(sequential_euler(prob, x, x, grid)[-1] - end))
    sol = scipy.integrate.solve_ivp(lambda t, x: prob.rhs(t, x, x0), (0.0, grid[-1]), x0, method="DOP853",
                                    rtol=1e-12, atol=1e-12 * np.asarray(X_BAR))
    xh = np.array([r[1:5] for r in rows]) / np.asarray(X_BAR)
    v_printed = np.array([r[5] for r in rows])
    best = np.inf
    cross = PAIRS[4:]
    for sq in itertools.permutations(range(4)):
        for perm in itertools.permutations(range(6)):
            mono = [(sq[p], sq[p]) for p in range(4)] + [cross[perm[p]] for p in range(6)]
            v = sum(a * xh[:, i] * xh[:, j] for a, (i, j) in zip(PAPER_COEFFICIENTS, mono, strict=True))
            best = min(best, float(np.abs(v - v_printed).max()))
    lo = np.array([f.low for f in prob.factors])
    hi = np.array([f.high for f in prob.factors])
    radial = [c[1] * c[3] ** 2 - A_M3PS2 / c[1] ** 2 for c in itertools.product(*zip(lo, hi, strict=True))]
    return {"rounding_spread": spread.tolist(), "table3_error": (end - np.array(rows[-1][1:5])).tolist(),
            "dop853_minus_euler": (sol.y[:, -1] - end).tolist(), "best_reordering_v_error": best,
            "radial_accel_range_mps2": [float(min(radial)), float(max(radial))],
            "drag_accel_mps2": float(prob.extra["c_per_m"] * X_BAR[2] ** 2)}


def v_of(coefficients, x) -> float:
    """v of eq. (9) at a physical state x = (xi, r, V, w)."""
    xh = np.asarray(x, dtype=float) / np.asarray(X_BAR)
    return float(sum(a * xh[i] * xh[j] for a, (i, j) in zip(coefficients, PAIRS, strict=True)))
