"""The SIL plant: the true nonlinear, perturbed motion in the Greenwich frame.

  r'' = g(r) - 2 [w x] r' - [w x]^2 r + a_sun + a_moon + a_srp + u,   w = (0, 0, eps)

integrated with scipy's DOP853 over each control period with the command held (zero-order
hold). The central field and the frame terms are evaluated exactly at every integrator stage;
the small accelerations — the non-central geopotential, Sun, Moon, SRP, together < 2e-8
km/s^2 — are evaluated at the start of each period and held over it. The satellite moves
|v| T <= 1.2 km in a period (19 m/s x 60 s in the paper's transient, metres in station
keeping) and the Moon < 1e-4 rad in 600 s, so the held value is off by < 1e-4 relative, below
2e-12 km/s^2: four orders under q. This keeps the stage evaluation at a few microseconds.

Each period also records the disturbance the linear model does not know,
  f = r''_true - (A~ X + A_ V + U)   (an acceleration, km/s^2)
sampled at the start of the period, to show whether |f| <= q held.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import DOP853

from gsscommon.model import R_S_KM, RATE_RADPS, geo_model
from sil import forces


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
        # absolute tolerances: 1 um in position, 1 nm/s in velocity (bounds are ~0.1 km)
        self.atol = np.array([1e-9, 1e-9, 1e-9, 1e-12, 1e-12, 1e-12])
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

    def frame_terms(self, r, v) -> np.ndarray:
        """-2 w x v - w x (w x r) for w = (0, 0, eps), written out (np.cross is slow here)."""
        eps = self.omega[2]
        return np.array([2.0 * eps * v[1] + eps * eps * r[0], -2.0 * eps * v[0] + eps * eps * r[1], 0.0])

    def period_start(self, t, r, v, u):
        """At the start of a period: the disturbance f the linear model does not know,
        f = true acceleration - (A~ X + A_ V + U), and the small accelerations to hold."""
        gravity = self.gravity.accel(r)
        ext = self.external(t, r)
        total = gravity + self.frame_terms(r, v) + ext + u
        x = r - self.r_station
        f = total - (self.a_tilde @ x + self.a_under @ v + u)
        central = -self.gravity.gm * r / np.linalg.norm(r) ** 3
        return f, gravity - central + ext

    def step(self, t: float, r: np.ndarray, v: np.ndarray, u: np.ndarray, period: float, held=None):
        # Small accelerations held over the period (see the module docstring).
        gm = self.gravity.gm
        if held is None:
            held = self.period_start(t, r, v, u)[1]
        held = held + u
        hx, hy, hz = (float(x) for x in held)
        eps = float(self.omega[2])
        eps2 = eps * eps

        def rhs(_t, y):
            self.evaluations += 1
            x, yy, z, vx, vy, vz = y
            k = -gm / (x * x + yy * yy + z * z) ** 1.5
            return np.array([vx, vy, vz, k * x + 2.0 * eps * vy + eps2 * x + hx,
                             k * yy - 2.0 * eps * vx + eps2 * yy + hy, k * z + hz])

        # scipy's DOP853 stepper directly (solve_ivp's per-call set-up costs as much as the
        # step itself here); it ends exactly at t + T.
        solver = DOP853(rhs, t, np.concatenate([r, v]), t + period, rtol=self.rtol,
                        atol=self.atol, first_step=period)
        for _ in range(100000):
            if solver.status != "running":
                break
            solver.step()
        if solver.status != "finished":
            raise RuntimeError(f"integration failed at t = {t}: {solver.status}")
        return solver.y[:3].copy(), solver.y[3:].copy()
