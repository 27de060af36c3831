"""Scenario files (TOML) of the SIL: loading and validation with messages that name the field."""
from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

from sil.plant import ForceConfig


class ScenarioError(ValueError):
    pass


@dataclass
class Control:
    lambda_deg: float = 45.0
    s_per_s: list = field(default_factory=lambda: [5e-4, 2e-4, 1.5e-4])
    tau_s: float = 2500.0
    alphas: list = field(default_factory=lambda: [1.0])
    period_s: float = 60.0
    q_kmps2: float = 2e-8
    umax_kmps2: float = 1e-4
    method: str = "normalized"
    zero_thrust: bool = False

    def node_flags(self, alpha: float) -> list[str]:
        return ["--lambda-deg", repr(self.lambda_deg), "--s", ",".join(repr(x) for x in self.s_per_s),
                "--tau-s", repr(self.tau_s), "--alpha", repr(alpha), "--period-s", repr(self.period_s),
                "--q-kmps2", repr(self.q_kmps2), "--umax-kmps2", repr(self.umax_kmps2),
                "--method", self.method] + (["--zero-thrust"] if self.zero_thrust else [])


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
    rtol: float = 1e-11
    path: Path | None = None


def _number(table: dict, key: str, where: str, default=None, positive=False, nonneg=False):
    if key not in table:
        if default is None:
            raise ScenarioError(f"{where}.{key}: missing")
        return default
    val = table[key]
    if isinstance(val, bool) or not isinstance(val, (int, float)):
        raise ScenarioError(f"{where}.{key}: expected a number, got {val!r}")
    if positive and not val > 0:
        raise ScenarioError(f"{where}.{key}: must be > 0, got {val!r}")
    if nonneg and not val >= 0:
        raise ScenarioError(f"{where}.{key}: must be >= 0, got {val!r}")
    return float(val)


def _vector(table: dict, key: str, where: str, default):
    val = table.get(key, default)
    if not isinstance(val, list) or len(val) != 3 or not all(isinstance(x, (int, float)) for x in val):
        raise ScenarioError(f"{where}.{key}: expected three numbers, got {val!r}")
    return [float(x) for x in val]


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
    known = {"name", "description", "epoch", "duration_days", "control", "initial", "forces", "navigation", "integrator"}
    for key in data:
        if key not in known:
            raise ScenarioError(f"{key}: unknown field (known: {', '.join(sorted(known))})")
    name = data.get("name", path.stem)
    try:
        epoch = datetime.fromisoformat(str(data.get("epoch", "2026-03-20T00:00:00+00:00")).replace("Z", "+00:00"))
    except ValueError:
        raise ScenarioError(f"epoch: not an ISO 8601 time: {data.get('epoch')!r}") from None
    if epoch.tzinfo is None:
        epoch = epoch.replace(tzinfo=timezone.utc)
    c = data.get("control", {})
    alphas = c.get("alphas", [c.get("alpha", 1.0)])
    if not isinstance(alphas, list) or not alphas or not all(isinstance(a, (int, float)) for a in alphas):
        raise ScenarioError(f"control.alphas: expected a list of numbers, got {alphas!r}")
    method = c.get("method", "normalized")
    if method not in ("normalized", "scaled_trace", "paper"):
        raise ScenarioError(f"control.method: expected normalized, scaled_trace or paper, got {method!r}")
    control = Control(
        lambda_deg=_number(c, "lambda_deg", "control", 45.0),
        s_per_s=_vector(c, "s_per_s", "control", [5e-4, 2e-4, 1.5e-4]),
        tau_s=_number(c, "tau_s", "control", 2500.0, positive=True),
        alphas=[float(a) for a in alphas],
        period_s=_number(c, "period_s", "control", 60.0, positive=True),
        q_kmps2=_number(c, "q_kmps2", "control", 2e-8, positive=True),
        umax_kmps2=_number(c, "umax_kmps2", "control", 1e-4, positive=True),
        method=method,
        zero_thrust=_bool(c, "zero_thrust", "control", False),
    )
    f = data.get("forces", {})
    deg = int(_number(f, "gravity_degree", "forces", 0.0, nonneg=True))
    order = int(_number(f, "gravity_order", "forces", float(deg), nonneg=True))
    if deg > 4 or order > deg:
        raise ScenarioError(f"forces.gravity_degree/order: need order <= degree <= 4, got {deg}/{order}")
    forces_cfg = ForceConfig(gravity_degree=deg, gravity_order=order, sun=_bool(f, "sun", "forces", False),
                             moon=_bool(f, "moon", "forces", False), srp=_bool(f, "srp", "forces", False),
                             cr=_number(f, "cr", "forces", 1.3, positive=True),
                             area_to_mass_m2pkg=_number(f, "area_to_mass_m2pkg", "forces", 0.02, nonneg=True))
    ini = data.get("initial", {})
    nav = data.get("navigation", {})
    integ = data.get("integrator", {})
    return Scenario(
        name=name, description=str(data.get("description", "")), epoch=epoch,
        duration_days=_number(data, "duration_days", "scenario", 1.0, positive=True),
        control=control, forces=forces_cfg,
        deviation_km=_vector(ini, "deviation_km", "initial", [0.0, 0.0, 0.0]),
        velocity_kmps=_vector(ini, "velocity_kmps", "initial", [0.0, 0.0, 0.0]),
        nav_pos_err_km=_number(nav, "pos_err_km", "navigation", 0.0, nonneg=True),
        nav_vel_err_kmps=_number(nav, "vel_err_kmps", "navigation", 0.0, nonneg=True),
        rtol=_number(integ, "rtol", "integrator", 1e-11, positive=True), path=path)
