"""The flight software's onboard orbit model (fsw/src/gss_orbit.c) from Python, through ctypes on
build/lib/libgssfsw.so: the accelerations the box law predicts, for the ground tools that measure
its error against the plant (tools/onboard_model.py) and for the runner's residual check.

Units: km, s, km/s, km/s^2; t in seconds since the epoch; Greenwich frame.
"""
from __future__ import annotations

import ctypes
from datetime import datetime
from pathlib import Path

import numpy as np

LIB_PATH = Path(__file__).resolve().parents[1] / "build" / "lib" / "libgssfsw.so"
N = 5  # GSS_FIELD_MAX_DEGREE + 1


class ModelStruct(ctypes.Structure):
    """gss_orbit_model_t (fsw/include/gss_design_types.h), field for field."""
    _fields_ = [("gm_km3ps2", ctypes.c_double), ("radius_km", ctypes.c_double), ("degree", ctypes.c_uint),
                ("c", (ctypes.c_double * N) * N), ("s", (ctypes.c_double * N) * N),
                ("rate_radps", ctypes.c_double), ("theta0_rad", ctypes.c_double), ("jd0_tt", ctypes.c_double),
                ("sun", ctypes.c_int), ("moon", ctypes.c_int), ("srp_k_km3ps2", ctypes.c_double)]


_lib = None


def library() -> ctypes.CDLL:
    global _lib
    if _lib is None:
        if not LIB_PATH.exists():
            raise FileNotFoundError(f"{LIB_PATH}: the flight library is not built (run make)")
        lib = ctypes.CDLL(str(LIB_PATH))
        dp = ctypes.POINTER(ctypes.c_double)
        mp = ctypes.POINTER(ModelStruct)
        lib.gss_orbit_model_default.argtypes = [mp, ctypes.c_double, ctypes.c_double]
        lib.gss_orbit_model_validate.argtypes = [mp]
        lib.gss_orbit_accel.argtypes = [mp, ctypes.c_double, dp, dp, dp, dp]
        lib.gss_orbit_bodies.argtypes = [mp, ctypes.c_double, dp, dp]
        lib.gss_orbit_shadow.argtypes = [dp, dp]
        lib.gss_orbit_shadow.restype = ctypes.c_double
        lib.gss_orbit_station_radius.argtypes = [mp, ctypes.c_double, dp]
        lib.gss_orbit_srp_k.argtypes = [ctypes.c_double, ctypes.c_double]
        lib.gss_orbit_srp_k.restype = ctypes.c_double
        lib.gss_atan2.argtypes = [ctypes.c_double, ctypes.c_double]
        lib.gss_atan2.restype = ctypes.c_double
        _lib = lib
    return _lib


def _dp(a: np.ndarray):
    return a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


class OnboardModel:
    """The onboard model at an epoch: defaults of gss_orbit_model_default (EGM96 4x4, Sun, Moon,
    SRP for C_R 1.3 and A/m 0.02), with the SRP constant of the given C_R and A/m."""

    def __init__(self, epoch: datetime, cr: float = 1.3, area_to_mass_m2pkg: float = 0.02, srp: bool = True,
                 sun: bool = True, moon: bool = True, degree: int = 4):
        from sil.plant import Frame
        lib = library()
        frame = Frame.at(epoch)
        self.m = ModelStruct()
        lib.gss_orbit_model_default(ctypes.byref(self.m), frame.jd0_tt, frame.theta0)
        self.m.srp_k_km3ps2 = lib.gss_orbit_srp_k(cr, area_to_mass_m2pkg) if srp else 0.0
        self.m.sun, self.m.moon, self.m.degree = int(sun), int(moon), int(degree)
        if lib.gss_orbit_model_validate(ctypes.byref(self.m)) != 0:
            raise ValueError("onboard model: invalid configuration")

    def accel(self, t: float, r, v=(0.0, 0.0, 0.0), u=(0.0, 0.0, 0.0)) -> np.ndarray:
        """Total acceleration r'' (Greenwich), km/s^2."""
        y = np.ascontiguousarray(np.concatenate([np.asarray(r, float), np.asarray(v, float)]))
        uu = np.ascontiguousarray(np.asarray(u, float))
        a = np.zeros(3)
        library().gss_orbit_accel(ctypes.byref(self.m), float(t), _dp(y), _dp(uu), _dp(a), None)
        return a

    def bodies(self, t: float):
        sun, moon = np.zeros(3), np.zeros(3)
        library().gss_orbit_bodies(ctypes.byref(self.m), float(t), _dp(sun), _dp(moon))
        return sun, moon

    def station_radius(self, lambda_deg: float) -> float:
        r = np.zeros(1)
        st = library().gss_orbit_station_radius(ctypes.byref(self.m), float(lambda_deg), _dp(r))
        if st != 0:
            raise ValueError(f"onboard model: station radius failed (status {st})")
        return float(r[0])
