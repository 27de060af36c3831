"""Scenario files (TOML) of the SIL: loading and validation with messages that name the field."""
from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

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
    nav_seed: int = 7                # the navigation errors' random stream
    rtol: float = 1e-11
    plant_mode: str = "fast"          # "fast" (compiled) or "reference" (scipy DOP853, Python forces)
    flight: Flight = field(default_factory=Flight)
    faults: Faults = field(default_factory=Faults)
    path: Path | None = None


# ---------------------------------------------------------------------------------------------
# The scenario file's schema: one declared model per table (pydantic, strict types, unknown keys
# forbidden, no inf or nan anywhere). Defaults of the control law are the flight software's
# (gss-design --names), filled in after validation; what only the flight software can judge (its
# design: alpha's range, stability at the period, the box's limits) the runner asks the node
# before the run (sil/run.py, preflight).

Finite = Annotated[float, Field(allow_inf_nan=False)]
Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNeg = Annotated[float, Field(ge=0, allow_inf_nan=False)]
Vector3 = Annotated[list[Finite], Field(min_length=3, max_length=3)]
Rate = Annotated[float, Field(ge=0, le=0.5, allow_inf_nan=False)]
# A scenario's name names its output folder (out/<name>): no path separators, no leading dot.
NAME_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$"


class _Table(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)


class ControlTable(_Table):
    lambda_deg: Finite | None = None
    s_per_s: Vector3 | None = None
    tau_s: Positive | None = None
    alpha: Finite | None = None
    alphas: Annotated[list[Finite], Field(min_length=1, max_length=32)] | None = None
    period_s: Positive | None = None
    # upper limits far above any GEO case, below where the flight's region arithmetic breaks
    q_kmps2: Annotated[float, Field(gt=0, le=1e-3, allow_inf_nan=False)] | None = None
    umax_kmps2: Annotated[float, Field(gt=0, le=1e-2, allow_inf_nan=False)] | None = None
    method: str | None = None
    zero_thrust: bool = False
    law: Literal["paper", "box"] = "paper"
    box_lon_deg: Positive = 0.05
    box_lat_deg: Positive = 0.05
    lon_window_deg: Positive | None = None
    ecc_radius: NonNeg | None = None

    @model_validator(mode="after")
    def _one_alpha_field(self):
        if self.alpha is not None and self.alphas is not None:
            raise ValueError("give alpha or alphas, not both")
        return self


class ForcesTable(_Table):
    gravity_degree: Annotated[int, Field(ge=0, le=4)] = 0
    gravity_order: Annotated[int, Field(ge=0, le=4)] | None = None
    sun: bool = False
    moon: bool = False
    srp: bool = False
    cr: Annotated[float, Field(gt=0, le=2.0, allow_inf_nan=False)] = 1.3  # 1 absorbing .. 2 mirror
    area_to_mass_m2pkg: Annotated[float, Field(ge=0, le=100.0, allow_inf_nan=False)] = 0.02  # sails: tens
    ephemeris: Literal[EPHEMERIDES] = "de421"

    @model_validator(mode="after")
    def _order_within_degree(self):
        if self.gravity_order is not None and self.gravity_order > self.gravity_degree:
            raise ValueError(f"gravity_order {self.gravity_order} above gravity_degree {self.gravity_degree}")
        return self


Offset = Annotated[float, Field(ge=-10000.0, le=10000.0, allow_inf_nan=False)]  # km, well inside r_S / 2
Speed = Annotated[float, Field(ge=-3.0, le=3.0, allow_inf_nan=False)]  # km/s: the orbital speed


class InitialTable(_Table):
    deviation_km: Annotated[list[Offset], Field(min_length=3, max_length=3)] = [0.0, 0.0, 0.0]
    velocity_kmps: Annotated[list[Speed], Field(min_length=3, max_length=3)] = [0.0, 0.0, 0.0]


class NavigationTable(_Table):
    pos_err_km: Annotated[float, Field(ge=0, le=100.0, allow_inf_nan=False)] = 0.0
    vel_err_kmps: Annotated[float, Field(ge=0, le=0.1, allow_inf_nan=False)] = 0.0
    latency_s: NonNeg = 0.0  # age of each fix when it reaches the flight software, s
    seed: Annotated[int, Field(ge=0, lt=2**63)] = 7  # the navigation errors' random stream


class IntegratorTable(_Table):
    rtol: Annotated[float, Field(ge=1e-14, le=1e-6, allow_inf_nan=False)] = 1e-11  # the fast plant's
    mode: Literal[MODES] = "fast"


class FlightTable(_Table):
    max_dev_pos_km: Positive | None = None
    max_dev_vel_kmps: Positive | None = None
    max_fix_age_s: NonNeg | None = None
    max_propagated_cycles: Annotated[int, Field(ge=1)] | None = None  # upper limit: the C side's
    safe_exit_cycles: Annotated[int, Field(ge=1, le=1000000)] | None = None


class FaultsTable(_Table):
    seed: Annotated[int, Field(ge=0, lt=2**63)] = 1
    drop: Rate = 0.0
    duplicate: Rate = 0.0
    corrupt: Rate = 0.0
    delay: Rate = 0.0
    reorder: Rate = 0.0
    invalid: Rate = 0.0
    delay_s: Annotated[float, Field(gt=0, le=1.0, allow_inf_nan=False)] = 0.05  # below the reply timeout
    restart_node_at_steps: list[Annotated[int, Field(gt=0)]] = []


class ScenarioFile(_Table):
    name: Annotated[str, Field(pattern=NAME_PATTERN)] | None = None
    description: str = ""
    epoch: str | datetime = "2026-03-20T00:00:00+00:00"
    duration_days: Annotated[float, Field(gt=0, le=36525.0, allow_inf_nan=False)] = 1.0  # at most a century
    control: ControlTable = ControlTable()
    initial: InitialTable = InitialTable()
    forces: ForcesTable = ForcesTable()
    navigation: NavigationTable = NavigationTable()
    integrator: IntegratorTable = IntegratorTable()
    flight: FlightTable = FlightTable()
    faults: FaultsTable = FaultsTable()


def _model_at(loc: tuple) -> type[BaseModel] | None:
    """The table model that holds the field at loc (for the list of known keys)."""
    model = ScenarioFile
    for part in loc[:-1]:
        field_info = model.model_fields.get(str(part))
        ann = getattr(field_info, "annotation", None)
        if not (isinstance(ann, type) and issubclass(ann, BaseModel)):
            return None
        model = ann
    return model


def _describe(err: dict) -> str:
    """One validation error as "table.field: what is wrong, got value"."""
    loc = tuple(err["loc"])
    where = ".".join(str(x) for x in loc if not isinstance(x, int)) or "scenario"
    tables = {"control", "initial", "forces", "navigation", "integrator", "flight", "faults"}
    if len(loc) == 1 and loc[0] not in tables:
        where = f"scenario.{where}"  # a top-level field, as "scenario.duration_days"
    if err["type"] == "extra_forbidden":
        model = _model_at(loc)
        known = ", ".join(sorted(model.model_fields)) if model is not None else ""
        return f"{where}: unknown field (known: {known})"
    msg = err["msg"].replace("Value error, ", "")
    if err["type"] == "finite_number":
        msg = "must be finite"
    elif err["type"] == "string_pattern_mismatch":
        msg = "letters, digits, '_', '.' and '-' only, at most 64, not starting with '.' (it names the output folder)"
    got = err.get("input")
    if isinstance(got, dict) and err["type"] != "model_type":
        return f"{where}: {msg}"
    return f"{where}: {msg}, got {got!r}"


def parse(data: dict, where: str = "") -> ScenarioFile:
    """The scenario's tables validated against the schema; ScenarioError lists every bad field."""
    try:
        return ScenarioFile.model_validate(data)
    except ValidationError as exc:
        lines = [_describe(e) for e in exc.errors()]
        raise ScenarioError(("\n".join(lines)) if not where else f"{where}: " + "\n".join(lines)) from None


def load(path: str | Path) -> Scenario:
    path = Path(path)
    try:
        if path.exists() and not path.is_file():
            raise ScenarioError(f"{path}: not a regular file")
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise ScenarioError(f"{path}: no such scenario file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"{path}: cannot read it ({getattr(exc, 'strerror', None) or exc})") from None
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: {exc}") from None
    return from_dict(data, path)


def from_dict(data: dict, path: Path | None = None) -> Scenario:
    """A Scenario from a scenario file's tables (validated; the flight software's defaults filled)."""
    sf = parse(data)
    name = sf.name if sf.name is not None else (path.stem if path is not None else "scenario")
    if not re.fullmatch(NAME_PATTERN, name):
        raise ScenarioError(f"name: the file name {name!r} is no valid scenario name; set name = \"...\" "
                            f"(letters, digits, _ . -)")
    try:
        epoch = parse_utc(str(sf.epoch))
    except ValueError:
        raise ScenarioError(f"scenario.epoch: not an ISO 8601 time, got {sf.epoch!r}") from None
    d = names.names()["defaults"]
    rules = names.names()["bound_rules"]
    c = sf.control
    if c.method is not None and c.method not in rules:
        raise ScenarioError(f"control.method: expected one of {', '.join(rules)}, got {c.method!r}")
    alphas = c.alphas if c.alphas is not None else [c.alpha if c.alpha is not None else d["alpha"]]
    folders = [f"alpha_{a:g}" for a in alphas]  # each alpha of a sweep has its own folder
    if len(set(folders)) < len(folders):
        raise ScenarioError(f"control.alphas: two values share a folder ({', '.join(folders)}), got {alphas!r}")
    control = Control(
        lambda_deg=_default(c.lambda_deg, d["lambda-deg"]),
        s_per_s=[float(x) for x in _default(c.s_per_s, d["s"])],
        tau_s=_default(c.tau_s, d["tau-s"]),
        alphas=[float(a) for a in alphas],
        period_s=_default(c.period_s, d["period-s"]),
        q_kmps2=_default(c.q_kmps2, d["q-kmps2"]),
        umax_kmps2=_default(c.umax_kmps2, d["umax-kmps2"]),
        method=c.method if c.method is not None else d["method"],
        zero_thrust=c.zero_thrust, law=c.law,
        box_lon_deg=float(c.box_lon_deg), box_lat_deg=float(c.box_lat_deg),
        lon_window_deg=None if c.lon_window_deg is None else float(c.lon_window_deg),
        ecc_radius=None if c.ecc_radius is None else float(c.ecc_radius),
    )
    f = sf.forces
    forces_cfg = ForceConfig(gravity_degree=f.gravity_degree,
                             gravity_order=f.gravity_degree if f.gravity_order is None else f.gravity_order,
                             sun=f.sun, moon=f.moon, srp=f.srp, cr=float(f.cr),
                             area_to_mass_m2pkg=float(f.area_to_mass_m2pkg), ephemeris=f.ephemeris)
    nav = sf.navigation
    if not nav.latency_s < control.period_s:
        raise ScenarioError(f"navigation.latency_s: less than one control period ({control.period_s:g} s), "
                            f"got {nav.latency_s!r}")
    fl = sf.flight
    limit = names.names()["max_propagated_cycles_limit"]
    if fl.max_propagated_cycles is not None and fl.max_propagated_cycles > limit:
        raise ScenarioError(f"flight.max_propagated_cycles: an integer in 1..{limit}, got {fl.max_propagated_cycles!r}")
    flight = Flight(max_dev_pos_km=_opt(fl.max_dev_pos_km), max_dev_vel_kmps=_opt(fl.max_dev_vel_kmps),
                    max_fix_age_s=_opt(fl.max_fix_age_s), max_propagated_cycles=fl.max_propagated_cycles,
                    safe_exit_cycles=fl.safe_exit_cycles)
    ft = sf.faults
    faults = Faults(seed=ft.seed, delay_s=float(ft.delay_s), restart_node_at_steps=sorted(ft.restart_node_at_steps),
                    **{k: float(getattr(ft, k)) for k in Faults.KINDS})
    return Scenario(
        name=name, description=sf.description, epoch=epoch, duration_days=float(sf.duration_days),
        control=control, forces=forces_cfg,
        deviation_km=[float(x) for x in sf.initial.deviation_km],
        velocity_kmps=[float(x) for x in sf.initial.velocity_kmps],
        nav_pos_err_km=float(nav.pos_err_km), nav_vel_err_kmps=float(nav.vel_err_kmps),
        nav_latency_s=float(nav.latency_s), nav_seed=int(nav.seed), rtol=float(sf.integrator.rtol), plant_mode=sf.integrator.mode,
        flight=flight, faults=faults, path=path)


def _default(val, default) -> float | list:
    return float(val) if isinstance(val, (int, float)) else (default if val is None else val)


def _opt(val) -> float | None:
    return None if val is None else float(val)
