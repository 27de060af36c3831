"""The SIL plant: the true nonlinear, perturbed motion in the Greenwich frame.

  r'' = g(r) - 2 [w x] r' - [w x]^2 r + a_sun + a_moon + a_srp + u,   w = (0, 0, eps)

integrated with scipy's DOP853 over each control period with the command held (zero-order
hold). Sun and Moon positions are taken at the start of each period and held over it (the
Moon moves < 1e-4 rad in 600 s: a relative change < 1e-4 of a 7e-9 km/s^2 acceleration).

Each period also records the disturbance the linear model does not know,
  f = r''_true - (A~ X + A_ V + U)   (an acceleration, km/s^2)
sampled at the start of the period, to show whether |f| <= q held.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from sil import forces
from tools.gss_model import R_S_KM, RATE_RADPS, geo_model


@dataclass
class ForceConfig:
    gravity_degree: int = 0          # 0: central field only (GM of EGM96)
    gravity_order: int = 0
    sun: bool = False
    moon: bool = False
    srp: bool = False
    cr: float = 1.3
    area_to_mass_m2pkg: float = 0.02


class Plant:
    def __init__(self, forces_cfg: ForceConfig, epoch, lambda_deg: float, rtol: float = 1e-11):
        self.cfg = forces_cfg
        self.gravity = forces.Gravity(forces_cfg.gravity_degree, forces_cfg.gravity_order)
        self.ephemeris = forces.Ephemeris(epoch)
        self.rtol = rtol
        lam = math.radians(lambda_deg)
        self.r_station = R_S_KM * np.array([math.cos(lam), math.sin(lam), 0.0])
        self.a_tilde, self.a_under, _ = geo_model(lambda_deg)
        self.omega = np.array([0.0, 0.0, RATE_RADPS])
        self.evaluations = 0

    def external(self, t: float, r: np.ndarray) -> np.ndarray:
        """Third bodies and SRP at time t (positions of Sun and Moon at t)."""
        a = np.zeros(3)
        if self.cfg.sun or self.cfg.moon or self.cfg.srp:
            r_sun, r_moon = self.ephemeris.sun_moon(t)
            if self.cfg.sun:
                a += forces.third_body(r, r_sun, forces.GM_SUN_KM3PS2)
            if self.cfg.moon:
                a += forces.third_body(r, r_moon, forces.GM_MOON_KM3PS2)
            if self.cfg.srp:
                a += forces.srp(r, r_sun, self.cfg.cr, self.cfg.area_to_mass_m2pkg)
        return a

    def accel(self, r, v, u, ext) -> np.ndarray:
        """Total acceleration in the rotating frame (eq. 5 with the real forces)."""
        w = self.omega
        return (self.gravity.accel(r) - 2.0 * np.cross(w, v) - np.cross(w, np.cross(w, r)) + ext + u)

    def disturbance(self, t, r, v, u) -> np.ndarray:
        """f = true acceleration - linear-model acceleration (A~ X + A_ V + U)."""
        x = r - self.r_station
        return self.accel(r, v, u, self.external(t, r)) - (self.a_tilde @ x + self.a_under @ v + u)

    def step(self, t: float, r: np.ndarray, v: np.ndarray, u: np.ndarray, period: float):
        ext = self.external(t, r)  # held over the period (see the module docstring)

        def rhs(_t, y):
            self.evaluations += 1
            return np.concatenate([y[3:], self.accel(y[:3], y[3:], u, ext)])

        sol = solve_ivp(rhs, (t, t + period), np.concatenate([r, v]), method="DOP853",
                        rtol=self.rtol, atol=[1e-9, 1e-9, 1e-9, 1e-12, 1e-12, 1e-12], first_step=period)
        if not sol.success:
            raise RuntimeError(f"integration failed at t = {t}: {sol.message}")
        y = sol.y[:, -1]
        return y[:3].copy(), y[3:].copy()
