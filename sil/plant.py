"""The SIL plant: the true nonlinear, perturbed motion in the Greenwich frame.

  r'' = g(r) - 2 [w x] r' - [w x]^2 r + a_sun + a_moon + a_srp + u,   w = (0, 0, eps)

integrated over each control period with the command u held (zero-order hold). Every force is
evaluated at every integrator stage, so the plant's accuracy does not depend on the control
period (docs/sil.md, "The plant", has the error budget and the command that measures each term).

Two modes fly the same model:

* ``fast`` (the default): the compiled core sil/plant/gss_plant.c (build/lib/libgssplant.so):
  the forces in C and ARKODE's Dormand-Prince 4(5) pair (SUNDIALS; at these step sizes it
  needs fewer evaluations than the 13-stage 7(8) pairs for the same error, measured), one call per
  period.
* ``reference``: scipy's DOP853 at rtol 1e-13 on the Python force models of sil/forces.py, the
  bodies from jplephem's own evaluation of the same file: a second, independent implementation
  of the integrator, the forces and the ephemeris, to test the fast path against.

Ephemeris of the Sun and the Moon: JPL DE421 (skyfield's loader on the file that the
skyfield-data package bundles: offline) or the analytic series of sil/forces.py.

Each period also records the disturbance the linear model does not know,
  f = r''_true - (A~ X + A_ V + U)   (an acceleration, km/s^2)
sampled at the start of the period, to show whether |f| <= q held.
"""
from __future__ import annotations

import ctypes
import math
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

import numpy as np
from scipy.integrate import DOP853

from gsscommon.model import R_S_KM, RATE_RADPS, geo_model
from sil import forces

ROOT = Path(__file__).resolve().parents[1]
LIB = ROOT / "build" / "lib" / "libgssplant.so"
EPHEMERIDES = ("de421", "analytic")
MODES = ("fast", "reference")
# Absolute tolerances: 1 um in position, 1 nm/s in velocity (the bounds are ~0.1 km).
ATOL = (1e-9, 1e-9, 1e-9, 1e-12, 1e-12, 1e-12)
REFERENCE_RTOL = 1e-13
REFERENCE_ATOL = (1e-10, 1e-10, 1e-10, 1e-13, 1e-13, 1e-13)


class PlantError(RuntimeError):
    pass


@dataclass
class ForceConfig:
    gravity_degree: int = 0          # 0: central field only (GM of EGM96)
    gravity_order: int = 0
    sun: bool = False
    moon: bool = False
    srp: bool = False
    cr: float = 1.3
    area_to_mass_m2pkg: float = 0.02
    ephemeris: str = "de421"         # of the Sun and the Moon: "de421" or "analytic"


def _c_double_p(arr: np.ndarray) -> int:
    return arr.ctypes.data


_lib = None


def library() -> ctypes.CDLL:
    """The compiled core, loaded once (argument types declared)."""
    global _lib
    if _lib is None:
        if not LIB.exists():
            raise PlantError(f"{LIB} is missing: run `make` first")
        lib = ctypes.CDLL(str(LIB))
        d, i, p = ctypes.c_double, ctypes.c_int, ctypes.c_void_p
        sig = {
            "gss_plant_new": ([], p), "gss_plant_free": ([p], None),
            "gss_plant_set_gravity": ([p, d, d, i, p, p], i), "gss_plant_set_frame": ([p, d, d], i),
            "gss_plant_set_bodies": ([p, i, i, i, d, d, d, d, d], i), "gss_plant_use_analytic": ([p, d], i),
            "gss_plant_use_chebyshev": ([p, d, p], i), "gss_plant_set_segment": ([p, i, i, i, d, d, p], i),
            "gss_plant_set_linear": ([p, p, p, p], i), "gss_plant_set_tolerances": ([p, d, p], i),
            "gss_plant_step": ([p, d, d, p, p], i), "gss_plant_accel": ([p, d, p, p, p, p], i),
            "gss_plant_bodies": ([p, d, p, p, p, p], i), "gss_plant_evaluations": ([p], ctypes.c_int64),
        }
        for name, (args, res) in sig.items():
            fn = getattr(lib, name)
            fn.argtypes = args
            fn.restype = res
        _lib = lib
    return _lib


# ---- Frames ------------------------------------------------------------------------------

def precession_iau1976(jd_tt: float) -> np.ndarray:
    """ICRF (J2000 mean equator) to the mean equator and equinox of date: IAU 1976 precession
    (Lieske et al. 1977, A&A 58, 1: zeta_A, z_A, theta_A; P = R3(-z) R2(theta) R3(-zeta))."""
    tc = (jd_tt - 2451545.0) / 36525.0
    arcsec = math.pi / (180.0 * 3600.0)
    zeta = (2306.2181 * tc + 0.30188 * tc**2 + 0.017998 * tc**3) * arcsec
    z = (2306.2181 * tc + 1.09468 * tc**2 + 0.018203 * tc**3) * arcsec
    theta = (2004.3109 * tc - 0.42665 * tc**2 - 0.041833 * tc**3) * arcsec

    def r3(a):
        c, s = math.cos(a), math.sin(a)
        return np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])

    def r2(a):
        c, s = math.cos(a), math.sin(a)
        return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])

    return r3(-z) @ r2(theta) @ r3(-zeta)


class De421:
    """JPL DE421 from the skyfield-data package through skyfield's loader (no download)."""

    # (center, target) of the segments the plant needs, in gss_plant.h's order
    PAIRS = ((0, 10), (0, 3), (3, 399), (3, 301))
    _kernel = None

    @classmethod
    def kernel(cls):
        if cls._kernel is None:
            import warnings

            with warnings.catch_warnings():  # skyfield-data warns about its Earth-orientation file,
                warnings.simplefilter("ignore")  # which the plant does not use
                import skyfield_data
                from skyfield.api import Loader
                load = Loader(skyfield_data.get_skyfield_data_path(), expire=False, verbose=False)
                cls._kernel = load("de421.bsp")
        return cls._kernel

    def __init__(self):
        spk = self.kernel().spk
        self.segments = [spk.pairs[pair] for pair in self.PAIRS]
        # (init JD, interval days, coefficients [n][3][k], T_0 first), contiguous for the C core
        self.arrays = []
        for seg in self.segments:
            init_jd, len_days, coef = seg.load_array()  # coef: [3][n][k]
            coef = np.ascontiguousarray(np.transpose(coef, (1, 0, 2)), dtype=np.float64)
            self.arrays.append((float(init_jd), float(len_days), coef))

    def geocentric_icrf(self, jd0_tdb: float, days: float = 0.0):
        """Sun and Moon relative to the Earth at JD(TDB) jd0 + days, ICRF, km (jplephem's own
        evaluation, the two parts of the time kept apart). Outside the segments' span — the same
        rule as the compiled core: jplephem would extrapolate one interval past the end —
        PlantError."""
        for init_jd, len_days, coef in self.arrays:
            x = ((jd0_tdb - init_jd) + days) / len_days
            if not 0.0 <= x <= coef.shape[0]:
                raise PlantError(_CODES[3] + f" at JD(TDB) {jd0_tdb + days:.6f}")
        sun_ssb, emb_ssb, earth_emb, moon_emb = (seg.compute(jd0_tdb, days) for seg in self.segments)
        return sun_ssb - emb_ssb - earth_emb, moon_emb - earth_emb


@dataclass
class Frame:
    """The Greenwich frame of a run: r_G = R3(theta0 + eps t) M r_src, with M = the IAU 1976
    precession at the epoch (held) for ICRF bodies, identity for the analytic series (of date)."""
    jd0_utc: float
    theta0: float
    precession: np.ndarray

    @classmethod
    def at(cls, epoch: datetime) -> Frame:
        jd0 = forces.julian_date(epoch)
        return cls(jd0, forces.gmst_rad(jd0), precession_iau1976(jd0 + forces.TT_MINUS_UTC_S / 86400.0))

    @property
    def jd0_tt(self) -> float:
        return self.jd0_utc + forces.TT_MINUS_UTC_S / 86400.0  # TDB = TT within 2 ms

    def theta(self, t: float) -> float:
        return self.theta0 + RATE_RADPS * t


# ---- The plant ----------------------------------------------------------------------------

class Plant:
    def __init__(self, forces_cfg: ForceConfig, epoch: datetime, lambda_deg: float, rtol: float = 1e-11,
                 mode: str = "fast"):
        if forces_cfg.ephemeris not in EPHEMERIDES:
            raise ValueError(f"forces.ephemeris: expected one of {', '.join(EPHEMERIDES)}, "
                             f"got {forces_cfg.ephemeris!r}")
        if mode not in MODES:
            raise ValueError(f"integrator.mode: expected one of {', '.join(MODES)}, got {mode!r}")
        self.cfg = forces_cfg
        self.mode = mode
        self.rtol = rtol
        self.frame = Frame.at(epoch)
        lam = math.radians(lambda_deg)
        self.r_station = R_S_KM * np.array([math.cos(lam), math.sin(lam), 0.0])
        self.a_tilde, self.a_under, _ = geo_model(lambda_deg)
        self.gravity = forces.Gravity(forces_cfg.gravity_degree, forces_cfg.gravity_order)
        self.srp_k = 1e-3 * forces.P_SUN_NPM2 * forces_cfg.cr * forces_cfg.area_to_mass_m2pkg * forces.AU_KM**2
        self.de421 = De421() if forces_cfg.ephemeris == "de421" and self._bodies_on() else None
        self._ref_evaluations = 0
        self._core = None
        if mode == "fast":
            self._core = _Core(self)

    def _bodies_on(self) -> bool:
        return self.cfg.sun or self.cfg.moon or self.cfg.srp

    @property
    def evaluations(self) -> int:
        return self._core.evaluations() if self._core is not None else self._ref_evaluations

    # -- the reference: Python forces, per stage --
    def bodies_greenwich(self, t: float):
        """Sun and Moon in the Greenwich frame at t, km (Python evaluation)."""
        if self.de421 is not None:
            sun, moon = self.de421.geocentric_icrf(self.frame.jd0_tt, t / 86400.0)
            sun, moon = self.frame.precession @ sun, self.frame.precession @ moon
        else:
            jd_tt = self.frame.jd0_tt + t / 86400.0
            sun, moon = forces.sun_eci_km(jd_tt), forces.moon_eci_km(jd_tt)
        th = self.frame.theta(t)
        return forces.eci_to_greenwich(sun, th), forces.eci_to_greenwich(moon, th)

    def external(self, t: float, r: np.ndarray) -> np.ndarray:
        """Third bodies and SRP at t (Python evaluation)."""
        a = np.zeros(3)
        if self._bodies_on():
            r_sun, r_moon = self.bodies_greenwich(t)
            if self.cfg.sun:
                a += forces.third_body(r, r_sun, forces.GM_SUN_KM3PS2)
            if self.cfg.moon:
                a += forces.third_body(r, r_moon, forces.GM_MOON_KM3PS2)
            if self.cfg.srp:
                a += forces.srp(r, r_sun, self.cfg.cr, self.cfg.area_to_mass_m2pkg)
        return a

    def accel_reference(self, t: float, r: np.ndarray, v: np.ndarray, u: np.ndarray) -> np.ndarray:
        eps = RATE_RADPS
        frame = np.array([2.0 * eps * v[1] + eps * eps * r[0], -2.0 * eps * v[0] + eps * eps * r[1], 0.0])
        return self.gravity.accel(r) + frame + self.external(t, r) + u

    def accel(self, t: float, r: np.ndarray, v: np.ndarray, u: np.ndarray) -> np.ndarray:
        """The true acceleration at (t, r, v) under the command u, km/s^2."""
        if self._core is not None:
            return self._core.accel(t, r, v, u)[0]
        return self.accel_reference(t, r, v, u)

    def disturbance(self, t: float, r: np.ndarray, v: np.ndarray, u: np.ndarray) -> np.ndarray:
        """f = true acceleration - (A~ X + A_ V + U): what the linear model does not know."""
        if self._core is not None:
            return self._core.accel(t, r, v, u)[1]
        total = self.accel_reference(t, r, v, u)
        return total - (self.a_tilde @ (r - self.r_station) + self.a_under @ v + u)

    def step(self, t: float, r: np.ndarray, v: np.ndarray, u: np.ndarray, period: float):
        """(r, v) at t + period from (r, v) at t with u held."""
        if self._core is not None:
            return self._core.step(t, r, v, u, period)
        return self._step_reference(t, r, v, u, period)

    def _step_reference(self, t, r, v, u, period):
        u = np.asarray(u, dtype=float)

        def rhs(tt, y):
            self._ref_evaluations += 1
            return np.concatenate([y[3:], self.accel_reference(tt, y[:3], y[3:], u)])

        solver = DOP853(rhs, t, np.concatenate([r, v]), t + period, rtol=REFERENCE_RTOL,
                        atol=np.array(REFERENCE_ATOL), first_step=min(period, 600.0))
        for _ in range(100000):
            if solver.status != "running":
                break
            solver.step()
        if solver.status != "finished":
            raise PlantError(f"reference integration failed at t = {t}: {solver.status}")
        return solver.y[:3].copy(), solver.y[3:].copy()


class _Core:
    """The compiled plant (gss_plant.h) for one Plant: its configuration and I/O buffers."""

    def __init__(self, plant: Plant):
        lib = library()
        self.lib = lib
        self.h = lib.gss_plant_new()
        if not self.h:
            raise PlantError("gss_plant_new failed")
        g = plant.gravity
        c = np.zeros((5, 5))
        s = np.zeros((5, 5))
        c[: g.c.shape[0], : g.c.shape[1]] = g.c[:5, :5]
        s[: g.s.shape[0], : g.s.shape[1]] = g.s[:5, :5]
        self._keep = [c, s]
        cfg = plant.cfg
        fr = plant.frame
        checks = [
            lib.gss_plant_set_gravity(self.h, g.gm, g.radius, g.n_max, _c_double_p(c), _c_double_p(s)),
            lib.gss_plant_set_frame(self.h, RATE_RADPS, fr.theta0),
            lib.gss_plant_set_bodies(self.h, int(cfg.sun), int(cfg.moon), int(cfg.srp), forces.GM_SUN_KM3PS2,
                                     forces.GM_MOON_KM3PS2, plant.srp_k, forces.R_SUN_KM, forces.R_EGM96_KM),
        ]
        if plant.de421 is not None:
            m = np.ascontiguousarray(fr.precession)
            self._keep.append(m)
            checks.append(lib.gss_plant_use_chebyshev(self.h, fr.jd0_tt, _c_double_p(m)))
            for which, (init_jd, len_days, coef) in enumerate(plant.de421.arrays):
                self._keep.append(coef)
                checks.append(lib.gss_plant_set_segment(self.h, which, coef.shape[0], coef.shape[2], init_jd,
                                                        len_days, _c_double_p(coef)))
        else:
            checks.append(lib.gss_plant_use_analytic(self.h, fr.jd0_tt))
        rs = np.ascontiguousarray(plant.r_station)
        at = np.ascontiguousarray(plant.a_tilde)
        au = np.ascontiguousarray(plant.a_under)
        atol = np.array(ATOL)
        self._keep += [rs, at, au, atol]
        checks.append(lib.gss_plant_set_linear(self.h, _c_double_p(rs), _c_double_p(at), _c_double_p(au)))
        checks.append(lib.gss_plant_set_tolerances(self.h, plant.rtol, _c_double_p(atol)))
        if any(checks):
            self.close()
            raise PlantError(f"the compiled plant rejected its configuration (codes {checks})")
        # I/O buffers, their addresses taken once
        self.y = np.zeros(6)
        self.u = np.zeros(3)
        self.a = np.zeros(3)
        self.f = np.zeros(3)
        self.py, self.pu, self.pa, self.pf = (_c_double_p(x) for x in (self.y, self.u, self.a, self.f))
        self._step = lib.gss_plant_step
        self._accel = lib.gss_plant_accel

    def step(self, t, r, v, u, dt):
        self.y[:3] = r
        self.y[3:] = v
        self.u[:] = u
        code = self._step(self.h, t, dt, self.py, self.pu)
        if code:
            raise PlantError(_CODES.get(code, f"code {code}") + f" in the period from t = {t:.17g} s")
        return self.y[:3].copy(), self.y[3:].copy()

    def accel(self, t, r, v, u):
        self.y[:3] = r
        self.y[3:] = v
        self.u[:] = u
        code = self._accel(self.h, t, self.py, self.pu, self.pa, self.pf)
        if code:
            raise PlantError(_CODES.get(code, f"code {code}") + f" at t = {t:.17g} s")
        return self.a.copy(), self.f.copy()

    def bodies(self, t, r):
        sun, moon, nu = np.zeros(3), np.zeros(3), ctypes.c_double()
        rr = np.ascontiguousarray(r, dtype=float)
        code = self.lib.gss_plant_bodies(self.h, t, _c_double_p(rr), _c_double_p(sun), _c_double_p(moon),
                                         ctypes.addressof(nu))
        if code:
            raise PlantError(_CODES.get(code, f"code {code}") + f" at t = {t:.17g} s")
        return sun, moon, nu.value

    def evaluations(self) -> int:
        return int(self.lib.gss_plant_evaluations(self.h))

    def close(self):
        if self.h:
            self.lib.gss_plant_free(self.h)
            self.h = None

    def __del__(self):
        self.close()


_CODES = {1: "bad argument to the compiled plant", 2: "the integrator failed",
          3: "the time is outside the ephemeris (DE421: 1899-07-29 to 2053-10-09)"}
