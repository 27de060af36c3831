"""The station-keeping loop of seed 000 as a synthesis problem, in deviation coordinates.

State Z = (X, V) = (r - r_S, dr/dt) in the Greenwich frame (km, km/s). True nonlinear motion,
eq. (5): d2r/dt2 = -2 w x dr/dt - w x (w x r) - mu r / |r|^3 + u, with the continuous control
law of eqs. (21)-(22), u = K(alpha) Z, in which alpha in [0.8, 1.2] scales the controller's
model of A~ and A_ (the plant keeps the true ones). The station point r_S is an equilibrium of
the nonlinear motion (gravity balances the centrifugal term at r_S).

Uncontrolled factors: alpha, and the initial position deviation (x0, y0, z0), each uniform in
-300..300 km (the paper's Z0 = (100, 200, 300) km lies inside); the initial velocity deviation is
zero, as in the paper. Nondimensionalization: 100 km for positions, 0.01 km/s (100 km times the
kinematic gain scale 1e-4 1/s) for velocities. One day sampled every 5 min (the slowest pole,
s_33 = 1.5e-4 1/s, decays e^-13 over that time; much longer and the deviations fall below the
integrator's absolute tolerance).
"""
from __future__ import annotations

import numpy as np

from gsscommon.model import MU_KM3PS2, R_S_KM, RATE_RADPS, gain_eq22
from tools.lyapunov_synth.problem import Factor, Problem

LAMBDA_DEG = 45.0
S_PER_S = (5e-4, 2e-4, 1.5e-4)
TAU_S = 2500.0
POS_SCALE_KM = 100.0
VEL_SCALE_KMPS = 0.01


def problem(trajectories: int = 40, duration_s: float = 86400.0, dt_s: float = 300.0,
            max_offset_km: float = 300.0) -> Problem:
    lam = np.radians(LAMBDA_DEG)
    r_s = R_S_KM * np.array([np.cos(lam), np.sin(lam), 0.0])
    omega_vec = np.array([0.0, 0.0, RATE_RADPS])
    gains = {}

    def gain(alpha: float) -> np.ndarray:
        key = float(alpha)
        if key not in gains:
            gains[key] = gain_eq22(LAMBDA_DEG, S_PER_S, TAU_S, key)
        return gains[key]

    def rhs(_t: float, z: np.ndarray, factors: np.ndarray) -> np.ndarray:
        # Eq. (5) minus its value at the station (zero: mu / r_S^3 = eps^2), arranged without
        # cancellation so that the small deviations late in a run keep their relative accuracy:
        # r / rho^3 - r_S / r_S^3 = X / rho^3 + r_S (r_S^3 - rho^3) / (rho^3 r_S^3), with
        # r_S^3 - rho^3 = (r_S - rho)(r_S^2 + r_S rho + rho^2), r_S - rho = -(2 r_S.X + |X|^2) / (r_S + rho).
        x = z[:3]
        v = z[3:]
        rho = np.linalg.norm(r_s + x)
        ds = -(2.0 * r_s @ x + x @ x) / (R_S_KM + rho)
        inv_diff = ds * (R_S_KM**2 + R_S_KM * rho + rho**2) / (rho**3 * R_S_KM**3)
        gravity = -MU_KM3PS2 * (x / rho**3 + r_s * inv_diff)
        centrifugal = RATE_RADPS**2 * np.array([x[0], x[1], 0.0])
        u = gain(factors[0]) @ z
        acc = -2.0 * np.cross(omega_vec, v) + centrifugal + gravity + u
        return np.concatenate([v, acc])

    def initial_state(factors: np.ndarray) -> np.ndarray:
        return np.array([factors[1], factors[2], factors[3], 0.0, 0.0, 0.0])

    return Problem(
        name="geo",
        state_names=["x", "y", "z", "vx", "vy", "vz"],
        state_units=["km", "km", "km", "km/s", "km/s", "km/s"],
        rhs=rhs,
        initial_state=initial_state,
        factors=[Factor("alpha", 0.8, 1.2, ""),
                 Factor("x0", -max_offset_km, max_offset_km, "km"),
                 Factor("y0", -max_offset_km, max_offset_km, "km"),
                 Factor("z0", -max_offset_km, max_offset_km, "km")],
        x_bar=[POS_SCALE_KM] * 3 + [VEL_SCALE_KMPS] * 3,
        duration_s=duration_s,
        dt_s=dt_s,
        trajectories=trajectories,
        extra={"lambda_deg": LAMBDA_DEG, "s_per_s": list(S_PER_S), "tau_s": TAU_S,
               "mu_km3ps2": MU_KM3PS2, "rate_radps": RATE_RADPS},
    )


def flight_p_nondimensional(design_json: dict) -> np.ndarray:
    """P(C = I) of gss-design (km, km/s units) as the form of x^ = Z / x_bar: D P D."""
    p = np.array(design_json["closed_loop"]["P_lyapunov_C_identity"], dtype=float)
    d = np.diag([POS_SCALE_KM] * 3 + [VEL_SCALE_KMPS] * 3)
    return d @ p @ d
