"""Scenario files (TOML) of the SIL: loading and validation with messages that name the field."""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path

from gsscommon import names
from gsscommon.utc import parse_utc
from sil.plant import EPHEMERIDES, MODES, ForceConfig


class ScenarioError(ValueError):
    pass


@dataclass
class Control:
    """The law and its disturbance bound; a field missing from the scenario takes the flight
    software's default (gss-design --names, i.e. gss_flight_config_default)."""
    lambda_deg: float
    s_per_s: list
    tau_s: float
    alphas: list
    period_s: float
    q_kmps2: float
    umax_kmps2: float
    method: str
    zero_thrust: bool = False
    law: str = "paper"              # "paper" (about the station) or "box" (about the onboard reference)
    box_lon_deg: float = 0.05       # the allocated box (law "box"), deg
    box_lat_deg: float = 0.05
    lon_window_deg: float | None = None  # the plan's mean-longitude window (None: the flight's default)
    ecc_radius: float | None = None      # the plan's eccentricity circle (None: the flight's default)

    def node_flags(self, alpha: float) -> list[str]:
        return ["--lambda-deg", repr(self.lambda_deg), "--s", ",".join(repr(x) for x in self.s_per_s),
                "--tau-s", repr(self.tau_s), "--alpha", repr(alpha), "--period-s", repr(self.period_s),
                "--q-kmps2", repr(self.q_kmps2), "--umax-kmps2", repr(self.umax_kmps2),
                "--method", self.method] + (["--zero-thrust"] if self.zero_thrust else [])

    def law_flags(self, epoch: datetime, forces_cfg: ForceConfig) -> list[str]:
        """The box law's flags: the box, and the onboard model's epoch and SRP constant (the
        scenario's nominal C_R and A/m: what the flight software is told)."""
        if self.law != "box":
            return []
        from sil import forces as f
        from sil.plant import Frame
        frame = Frame.at(epoch)
        srp_k = 1e-3 * f.P_SUN_NPM2 * forces_cfg.cr * forces_cfg.area_to_mass_m2pkg * f.AU_KM**2 \
            if forces_cfg.srp else 0.0
        plan = [] if self.lon_window_deg is None else ["--lon-window-deg", repr(self.lon_window_deg)]
        plan += [] if self.ecc_radius is None else ["--ecc-radius", repr(self.ecc_radius)]
        return ["--law", "box", "--box-lon-deg", repr(self.box_lon_deg), "--box-lat-deg", repr(self.box_lat_deg),
                "--epoch-jd-tt", repr(frame.jd0_tt), "--theta0-rad", repr(frame.theta0),
                "--srp-k-km3ps2", repr(srp_k), *plan]


@dataclass
class Flight:
    """Flight-step validation and mode settings (gss_flight_config_t); None: the node's default."""
    max_dev_pos_km: float | None = None
    max_dev_vel_kmps: float | None = None
    max_fix_age_s: float | None = None
    max_propagated_cycles: int | None = None
    safe_exit_cycles: int | None = None

    def node_flags(self) -> list[str]:
        out = []
        for key, flag in (("max_dev_pos_km", "--max-dev-pos-km"), ("max_dev_vel_kmps", "--max-dev-vel-kmps"),
                          ("max_fix_age_s", "--max-fix-age-s"), ("max_propagated_cycles", "--max-propagated-cycles"),
                          ("safe_exit_cycles", "--safe-exit-cycles")):
            val = getattr(self, key)
            if val is not None:
                out += [flag, repr(val)]
        return out


@dataclass
class Faults:
    """Fault injection on the state messages (rates per message, in [0, 0.5]) and node restarts."""
    seed: int = 1
    drop: float = 0.0        # never delivered
    duplicate: float = 0.0   # delivered twice
    corrupt: float = 0.0     # bytes flipped (the node's CRC check must catch it)
    delay: float = 0.0       # delivered late within the step (delay_s)
    reorder: float = 0.0     # held back and delivered after the next step's message
    invalid: float = 0.0     # delivered with the navigation's valid flag cleared (no fix)
    delay_s: float = 0.05
    restart_node_at_steps: list = field(default_factory=list)

    # The per-message kinds, in the order the runner draws them.
    KINDS = ("drop", "duplicate", "corrupt", "delay", "reorder", "invalid")

    def any(self) -> bool:
        return any(getattr(self, k) for k in self.KINDS) or bool(self.restart_node_at_steps)


@dataclass
class Scenario:
    name: str
    description: str
    epoch: datetime
    duration_days: float
    control: Control
    forces: ForceConfig
    deviation_km: list
    velocity_kmps: list
    nav_pos_err_km: float = 0.0
    nav_vel_err_kmps: float = 0.0
    nav_latency_s: float = 0.0       # age of each fix when it reaches the flight software, s
    rtol: float = 1e-11
    plant_mode: str = "fast"          # "fast" (compiled) or "reference" (scipy DOP853, Python forces)
    flight: Flight = field(default_factory=Flight)
    faults: Faults = field(default_factory=Faults)
    path: Path | None = None


def _number(table: dict, key: str, where: str, default=None, positive=False, nonneg=False):
    if key not in table:
        if default is None:
            raise ScenarioError(f"{where}.{key}: missing")
        return default
    val = table[key]
    if isinstance(val, bool) or not isinstance(val, (int, float)):
        raise ScenarioError(f"{where}.{key}: expected a number, got {val!r}")
    if not math.isfinite(val):  # TOML has inf and nan; no field means either
        raise ScenarioError(f"{where}.{key}: must be finite, got {val!r}")
    if positive and not val > 0:
        raise ScenarioError(f"{where}.{key}: must be > 0, got {val!r}")
    if nonneg and not val >= 0:
        raise ScenarioError(f"{where}.{key}: must be >= 0, got {val!r}")
    return float(val)


def _vector(table: dict, key: str, where: str, default):
    val = table.get(key, default)
    if (not isinstance(val, list) or len(val) != 3 or
            not all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in val)):
        raise ScenarioError(f"{where}.{key}: expected three finite numbers, got {val!r}")
    return [float(x) for x in val]


def _choice(table: dict, key: str, where: str, choices, default: str) -> str:
    val = table.get(key, default)
    if not isinstance(val, str) or val not in choices:
        raise ScenarioError(f"{where}.{key}: expected one of {', '.join(choices)}, got {val!r}")
    return val


def _bool(table: dict, key: str, where: str, default: bool) -> bool:
    val = table.get(key, default)
    if not isinstance(val, bool):
        raise ScenarioError(f"{where}.{key}: expected true or false, got {val!r}")
    return val


def load(path: str | Path) -> Scenario:
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise ScenarioError(f"{path}: no such scenario file") from None
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: {exc}") from None
    known = {"name", "description", "epoch", "duration_days", "control", "initial", "forces", "navigation",
             "integrator", "flight", "faults"}
    for key in data:
        if key not in known:
            raise ScenarioError(f"{key}: unknown field (known: {', '.join(sorted(known))})")
    for key in ("control", "initial", "forces", "navigation", "integrator", "flight", "faults"):
        if key in data and not isinstance(data[key], dict):
            raise ScenarioError(f"{key}: expected a table ([{key}]), got {data[key]!r}")
    name = data.get("name", path.stem)
    try:
        epoch = parse_utc(str(data.get("epoch", "2026-03-20T00:00:00+00:00")))
    except ValueError:
        raise ScenarioError(f"epoch: not an ISO 8601 time: {data.get('epoch')!r}") from None
    c = data.get("control", {})
    _known(c, "control", {"lambda_deg", "s_per_s", "tau_s", "alpha", "alphas", "period_s", "q_kmps2", "umax_kmps2",
                          "method", "zero_thrust", "law", "box_lon_deg", "box_lat_deg", "lon_window_deg", "ecc_radius"})
    alphas = c.get("alphas", [c.get("alpha", names.names()["defaults"]["alpha"])])
    if not isinstance(alphas, list) or not alphas or not all(isinstance(a, (int, float)) for a in alphas):
        raise ScenarioError(f"control.alphas: expected a list of numbers, got {alphas!r}")
    d = names.names()["defaults"]
    rules = names.names()["bound_rules"]
    method = _choice(c, "method", "control", rules, d["method"])
    control = Control(
        lambda_deg=_number(c, "lambda_deg", "control", d["lambda-deg"]),
        s_per_s=_vector(c, "s_per_s", "control", d["s"]),
        tau_s=_number(c, "tau_s", "control", d["tau-s"], positive=True),
        alphas=[float(a) for a in alphas],
        period_s=_number(c, "period_s", "control", d["period-s"], positive=True),
        q_kmps2=_number(c, "q_kmps2", "control", d["q-kmps2"], positive=True),
        umax_kmps2=_number(c, "umax_kmps2", "control", d["umax-kmps2"], positive=True),
        method=method,
        zero_thrust=_bool(c, "zero_thrust", "control", False),
        law=_choice(c, "law", "control", ("paper", "box"), "paper"),
        box_lon_deg=_number(c, "box_lon_deg", "control", 0.05, positive=True),
        box_lat_deg=_number(c, "box_lat_deg", "control", 0.05, positive=True),
        lon_window_deg=_number(c, "lon_window_deg", "control", positive=True) if "lon_window_deg" in c else None,
        ecc_radius=_number(c, "ecc_radius", "control", nonneg=True) if "ecc_radius" in c else None,
    )
    f = data.get("forces", {})
    _known(f, "forces", {"gravity_degree", "gravity_order", "sun", "moon", "srp", "cr", "area_to_mass_m2pkg",
                         "ephemeris"})
    ephemeris = _choice(f, "ephemeris", "forces", EPHEMERIDES, "de421")
    deg = _count(f, "gravity_degree", "forces", 0, 4)
    deg = 0 if deg is None else deg
    order = _count(f, "gravity_order", "forces", 0, 4)
    order = deg if order is None else order
    if deg > 4 or order > deg:
        raise ScenarioError(f"forces.gravity_degree/order: need order <= degree <= 4, got {deg}/{order}")
    forces_cfg = ForceConfig(gravity_degree=deg, gravity_order=order, sun=_bool(f, "sun", "forces", False),
                             moon=_bool(f, "moon", "forces", False), srp=_bool(f, "srp", "forces", False),
                             cr=_number(f, "cr", "forces", 1.3, positive=True),
                             area_to_mass_m2pkg=_number(f, "area_to_mass_m2pkg", "forces", 0.02, nonneg=True),
                             ephemeris=ephemeris)
    ini = data.get("initial", {})
    _known(ini, "initial", {"deviation_km", "velocity_kmps"})
    nav = data.get("navigation", {})
    _known(nav, "navigation", {"pos_err_km", "vel_err_kmps", "latency_s"})
    latency = _number(nav, "latency_s", "navigation", 0.0, nonneg=True)
    if not latency < control.period_s:
        raise ScenarioError(f"navigation.latency_s: less than one control period ({control.period_s:g} s), "
                            f"got {latency!r}")
    integ = data.get("integrator", {})
    _known(integ, "integrator", {"rtol", "mode"})
    plant_mode = _choice(integ, "mode", "integrator", MODES, "fast")
    flight = _flight(data.get("flight", {}))
    faults = _faults(data.get("faults", {}))
    return Scenario(
        name=name, description=str(data.get("description", "")), epoch=epoch,
        duration_days=_number(data, "duration_days", "scenario", 1.0, positive=True),
        control=control, forces=forces_cfg,
        deviation_km=_vector(ini, "deviation_km", "initial", [0.0, 0.0, 0.0]),
        velocity_kmps=_vector(ini, "velocity_kmps", "initial", [0.0, 0.0, 0.0]),
        nav_pos_err_km=_number(nav, "pos_err_km", "navigation", 0.0, nonneg=True),
        nav_vel_err_kmps=_number(nav, "vel_err_kmps", "navigation", 0.0, nonneg=True),
        nav_latency_s=latency,
        rtol=_rtol(integ), plant_mode=plant_mode,
        flight=flight, faults=faults,
        path=path)


def _rtol(integ: dict) -> float:
    rtol = _number(integ, "rtol", "integrator", 1e-11, positive=True)
    if not 1e-14 <= rtol <= 1e-6:
        raise ScenarioError(f"integrator.rtol: in [1e-14, 1e-6] (the fast plant's relative tolerance), got {rtol!r}")
    return rtol


def _known(table: dict, where: str, keys) -> None:
    for key in table:
        if key not in keys:
            raise ScenarioError(f"{where}.{key}: unknown field (known: {', '.join(sorted(keys))})")


def _count(table: dict, key: str, where: str, lo: int, hi: int):
    if key not in table:
        return None
    val = table[key]
    if isinstance(val, bool) or not isinstance(val, int) or not lo <= val <= hi:
        raise ScenarioError(f"{where}.{key}: expected an integer in {lo}..{hi}, got {val!r}")
    return val


def _flight(t: dict) -> Flight:
    _known(t, "flight", {"max_dev_pos_km", "max_dev_vel_kmps", "max_fix_age_s", "max_propagated_cycles",
                         "safe_exit_cycles"})
    opt = {k: _number(t, k, "flight", positive=(k != "max_fix_age_s"), nonneg=True) if k in t else None
           for k in ("max_dev_pos_km", "max_dev_vel_kmps", "max_fix_age_s")}
    return Flight(max_dev_pos_km=opt["max_dev_pos_km"], max_dev_vel_kmps=opt["max_dev_vel_kmps"],
                  max_fix_age_s=opt["max_fix_age_s"],
                  max_propagated_cycles=_count(t, "max_propagated_cycles", "flight", 1,
                                               names.names()["max_propagated_cycles_limit"]),
                  safe_exit_cycles=_count(t, "safe_exit_cycles", "flight", 1, 1000000))


def _faults(t: dict) -> Faults:
    rates = Faults.KINDS
    _known(t, "faults", set(rates) | {"seed", "delay_s", "restart_node_at_steps"})
    vals = {}
    for k in rates:
        vals[k] = _number(t, k, "faults", 0.0, nonneg=True)
        if vals[k] > 0.5:
            raise ScenarioError(f"faults.{k}: a rate per message in [0, 0.5], got {vals[k]!r}")
    delay_s = _number(t, "delay_s", "faults", 0.05, positive=True)
    if delay_s > 1.0:
        raise ScenarioError(f"faults.delay_s: at most 1 s (it must stay below the reply timeout), got {delay_s!r}")
    restarts = t.get("restart_node_at_steps", [])
    if (not isinstance(restarts, list) or
            not all(isinstance(x, int) and not isinstance(x, bool) and x > 0 for x in restarts)):
        raise ScenarioError(f"faults.restart_node_at_steps: expected a list of steps > 0, got {restarts!r}")
    seed = t.get("seed", 1)
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise ScenarioError(f"faults.seed: expected an integer, got {seed!r}")
    return Faults(seed=seed, delay_s=delay_s, restart_node_at_steps=sorted(restarts), **vals)
