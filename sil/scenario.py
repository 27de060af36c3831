"""Scenario files (TOML) of the SIL: loading and validation with messages that name the field."""
from __future__ import annotations

import functools
import re
import tomllib
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, create_model, model_validator

from gsscommon import names
from gsscommon.utc import parse_utc
from sil.plant import EPHEMERIDES, MODES, ForceConfig


class ScenarioError(ValueError):
    pass


class Control:
    """The law, its disturbance bound and the box: every flight parameter a scenario's [control]
    sets (gss_params.h, scenario key "control.*"; gsscommon.names.scenario_params), each an
    attribute of the key's name holding the file's value or the flight software's default
    (gss-design --names), plus alphas (the runs' alpha values) and zero_thrust (gss-node's
    --zero-thrust: the free-drift runs)."""

    def __init__(self, values: dict, alphas: list[float], zero_thrust: bool = False):
        for p in names.scenario_params("control"):
            key = p["scenario"].split(".", 1)[1]
            default = p["default"]
            if p["kind"] == "number":
                default = float(default)
            elif p["kind"] == "triple":
                default = [float(x) for x in default]
            setattr(self, key, values.get(key, default))
        self.alphas = alphas
        self.zero_thrust = zero_thrust

    def node_flags(self, alpha: float) -> list[str]:
        """The flags of every control parameter both laws read, with its value (the file's or the
        flight's default) and the run's alpha."""
        out = []
        for p in names.scenario_params("control"):
            key = p["scenario"].split(".", 1)[1]
            if p["law"] == "any" and p["kind"] != "law":
                out += ["--" + p["flag"], names.flag_text(alpha if key == "alpha" else getattr(self, key))]
        return out + (["--zero-thrust"] if self.zero_thrust else [])

    def law_flags(self, epoch: datetime, forces_cfg: ForceConfig) -> list[str]:
        """The box law's flags (none under the paper's law): the law, the box and its plan's
        parameters, the onboard model's epoch and SRP constant (the scenario's nominal C_R and A/m:
        what the flight software is told)."""
        if self.law != "box":
            return []
        from sil import forces as f
        from sil.plant import Frame
        out = ["--law", "box"]
        for p in names.scenario_params("control"):
            if p["law"] == "box":
                out += ["--" + p["flag"], names.flag_text(getattr(self, p["scenario"].split(".", 1)[1]))]
        frame = Frame.at(epoch)
        srp_k = 1e-3 * f.P_SUN_NPM2 * forces_cfg.cr * forces_cfg.area_to_mass_m2pkg * f.AU_KM**2 \
            if forces_cfg.srp else 0.0
        return out + ["--epoch-jd-tt", repr(frame.jd0_tt), "--theta0-rad", repr(frame.theta0),
                      "--srp-k-km3ps2", repr(srp_k)]

    def __eq__(self, other) -> bool:
        return isinstance(other, Control) and vars(self) == vars(other)


class Flight:
    """Flight-step validation and mode settings a scenario's [flight] sets (gss_params.h, scenario
    key "flight.*"): an attribute per key, None where the file gives none (the node's default)."""

    def __init__(self, values: dict | None = None):
        values = values or {}
        for p in names.scenario_params("flight"):
            key = p["scenario"].split(".", 1)[1]
            setattr(self, key, values.get(key))

    def __eq__(self, other) -> bool:
        return isinstance(other, Flight) and vars(self) == vars(other)

    def node_flags(self) -> list[str]:
        out = []
        for p in names.scenario_params("flight"):
            val = getattr(self, p["scenario"].split(".", 1)[1])
            if val is not None:
                out += ["--" + p["flag"], names.flag_text(val)]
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


# The box law's onboard model (fsw gss_orbit.h, gss_orbit_model_default): what the flight software
# knows of the forces. [forces] is what it is told; a plant flying other forces is a [truth] entry.
ONBOARD_FORCES = {"gravity_degree": 4, "gravity_order": 4, "sun": True, "moon": True}


@dataclass
class NavTruth:
    """The navigation errors the plant makes (the truth), apart from the bound the flight software is
    told ([navigation] pos_err_km, vel_err_kmps). Default: today's, uniform per axis within the told
    bound. model "gaussian": per axis sigma = bound / 3 (the bound at 3 sigma of each axis; the norm
    exceeds it on ~3 % of fixes). scale multiplies the random part (an error larger than declared
    when > 1). bias_*: constant offsets in the local radial / along-track / cross-track frame.
    correlation_time_s: first-order Gauss-Markov correlation of the gaussian part (0: white)."""
    model: str = "uniform"
    scale: float = 1.0
    bias_pos_km: list = field(default_factory=lambda: [0.0, 0.0, 0.0])
    bias_vel_kmps: list = field(default_factory=lambda: [0.0, 0.0, 0.0])
    correlation_time_s: float = 0.0

    def default(self) -> bool:
        return self == NavTruth()


@dataclass
class Truth:
    """What the plant does that the flight software is not told ([truth]); every entry defaults to
    "as the flight knows it". forces: the plant's own force model (None: [forces]). Accelerations
    in the local frame (radial, along-track, cross-track at the period's start, held over the
    period): a constant one, a random walk (its per-axis sigma grows by rw * sqrt(t)), impulses
    (velocity changes at the first step at or after each time). The thrust the plant applies:
    thrust_scale times the command, turned by thrust_pointing_deg about the axis perpendicular to
    the command and to the orbit normal."""
    forces: ForceConfig | None = None
    extra_accel_rtn_kmps2: list = field(default_factory=lambda: [0.0, 0.0, 0.0])
    random_walk_kmps2_per_sqrt_s: float = 0.0
    impulse_t_s: list = field(default_factory=list)
    impulse_dv_rtn_kmps: list = field(default_factory=list)
    thrust_scale: float = 1.0
    thrust_pointing_deg: float = 0.0
    seed: int = 11
    navigation: NavTruth = field(default_factory=NavTruth)

    def accelerations(self) -> bool:
        """Any extra acceleration or impulse."""
        return any(self.extra_accel_rtn_kmps2) or self.random_walk_kmps2_per_sqrt_s > 0 or bool(self.impulse_t_s)

    def thrust_error(self) -> bool:
        return self.thrust_scale != 1.0 or self.thrust_pointing_deg != 0.0

    def default(self) -> bool:
        return self.forces is None and not self.accelerations() and not self.thrust_error() and \
            self.navigation.default()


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
    flight: Flight = field(default_factory=lambda: Flight())
    faults: Faults = field(default_factory=Faults)
    truth: Truth = field(default_factory=Truth)
    path: Path | None = None

    @property
    def plant_forces(self) -> ForceConfig:
        """The forces the plant flies: the truth's own, else what the flight is told."""
        return self.truth.forces if self.truth.forces is not None else self.forces


# ---------------------------------------------------------------------------------------------
# The scenario file's schema (pydantic, strict types, unknown keys forbidden, no inf or nan
# anywhere): [control] and [flight] made from the flight parameters' declarations (gss-design
# --names; each value checked against its declared range with the flight software's message),
# the other tables declared here. Defaults of the control law are the flight software's, filled
# in after validation; what only the flight software can judge (its design: stability at the
# period, the box's limits, the region's reach) the runner asks the node before the run
# (sil/node_process.py, preflight).

Finite = Annotated[float, Field(allow_inf_nan=False)]
Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNeg = Annotated[float, Field(ge=0, allow_inf_nan=False)]
Vector3 = Annotated[list[Finite], Field(min_length=3, max_length=3)]
Rate = Annotated[float, Field(ge=0, le=0.5, allow_inf_nan=False)]
# A scenario's name names its output folder (out/<name>): no path separators, no leading dot.
NAME_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$"


class _Table(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)


def _param_type(p: dict):
    """A parameter's type in the scenario file (its range is the flight software's to judge: the
    runner asks it before the run, and its refusal names the field)."""
    kind = p["kind"]
    if kind == "triple":
        return Vector3
    if kind == "count":
        return Annotated[int, Field(ge=0, le=2**32 - 1)]
    if kind == "law":
        return Literal["paper", "box"]
    if kind == "rule":
        return str  # one of the bound rules (from_dict names them)
    return Finite


def _param_fields(table: str) -> dict:
    return {p["scenario"].split(".", 1)[1]: (_param_type(p) | None, None) for p in names.scenario_params(table)}


class _ControlBase(_Table):
    alphas: Annotated[list[Finite], Field(min_length=1, max_length=32)] | None = None
    zero_thrust: bool = False

    @model_validator(mode="after")
    def _one_alpha_field(self):
        if getattr(self, "alpha", None) is not None and self.alphas is not None:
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


Vector3Any = Annotated[list[Finite], Field(min_length=3, max_length=3)]


class TruthNavigationTable(_Table):
    model: Literal["uniform", "gaussian"] = "uniform"
    scale: Annotated[float, Field(ge=0, le=100.0, allow_inf_nan=False)] = 1.0
    bias_pos_km: Annotated[list[Annotated[float, Field(ge=-100.0, le=100.0, allow_inf_nan=False)]],
                           Field(min_length=3, max_length=3)] = [0.0, 0.0, 0.0]
    bias_vel_kmps: Annotated[list[Annotated[float, Field(ge=-0.1, le=0.1, allow_inf_nan=False)]],
                             Field(min_length=3, max_length=3)] = [0.0, 0.0, 0.0]
    correlation_time_s: Annotated[float, Field(ge=0, le=1e8, allow_inf_nan=False)] = 0.0

    @model_validator(mode="after")
    def _correlated_is_gaussian(self):
        if self.correlation_time_s > 0 and self.model != "gaussian":
            raise ValueError("correlation_time_s: correlated errors need model = \"gaussian\"")
        return self


Accel = Annotated[float, Field(ge=-1e-3, le=1e-3, allow_inf_nan=False)]  # km/s^2: at most 1 m/s^2


class TruthTable(_Table):
    gravity_degree: Annotated[int, Field(ge=0, le=4)] | None = None
    gravity_order: Annotated[int, Field(ge=0, le=4)] | None = None
    sun: bool | None = None
    moon: bool | None = None
    srp: bool | None = None
    cr: Annotated[float, Field(gt=0, le=2.0, allow_inf_nan=False)] | None = None
    area_to_mass_m2pkg: Annotated[float, Field(ge=0, le=100.0, allow_inf_nan=False)] | None = None
    extra_accel_rtn_kmps2: Annotated[list[Accel], Field(min_length=3, max_length=3)] = [0.0, 0.0, 0.0]
    random_walk_kmps2_per_sqrt_s: Annotated[float, Field(ge=0, le=1e-6, allow_inf_nan=False)] = 0.0
    impulse_t_s: Annotated[list[NonNeg], Field(max_length=10000)] = []
    impulse_dv_rtn_kmps: Annotated[list[Annotated[list[Annotated[float, Field(ge=-0.1, le=0.1, allow_inf_nan=False)]],
                                                  Field(min_length=3, max_length=3)]], Field(max_length=10000)] = []
    thrust_scale: Annotated[float, Field(ge=0, le=2.0, allow_inf_nan=False)] = 1.0
    thrust_pointing_deg: Annotated[float, Field(ge=-90.0, le=90.0, allow_inf_nan=False)] = 0.0
    seed: Annotated[int, Field(ge=0, lt=2**63)] = 11
    navigation: TruthNavigationTable = TruthNavigationTable()

    @model_validator(mode="after")
    def _impulses_paired(self):
        if len(self.impulse_t_s) != len(self.impulse_dv_rtn_kmps):
            raise ValueError(f"impulse_dv_rtn_kmps: one velocity change per time in impulse_t_s "
                             f"({len(self.impulse_t_s)} times, {len(self.impulse_dv_rtn_kmps)} changes)")
        return self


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


@functools.cache
def schema() -> type[BaseModel]:
    """The scenario file's model: [control] and [flight] from the flight parameters'
    declarations (gss-design --names), the other tables declared here."""
    control = create_model("ControlTable", __base__=_ControlBase, **_param_fields("control"))
    flight = create_model("FlightTable", __base__=_Table, **_param_fields("flight"))
    return create_model(
        "ScenarioFile", __base__=_Table,
        name=(Annotated[str, Field(pattern=NAME_PATTERN)] | None, None),
        description=(str, ""),
        epoch=(str | datetime, "2026-03-20T00:00:00+00:00"),
        duration_days=(Annotated[float, Field(gt=0, le=36525.0, allow_inf_nan=False)], 1.0),  # at most a century
        control=(control, control()), initial=(InitialTable, InitialTable()), forces=(ForcesTable, ForcesTable()),
        navigation=(NavigationTable, NavigationTable()), integrator=(IntegratorTable, IntegratorTable()),
        flight=(flight, flight()), faults=(FaultsTable, FaultsTable()), truth=(TruthTable, TruthTable()))


def _model_at(loc: tuple) -> type[BaseModel] | None:
    """The table model that holds the field at loc (for the list of known keys)."""
    model = schema()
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
    tables = {"control", "initial", "forces", "navigation", "integrator", "flight", "faults", "truth"}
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


def parse(data: dict, where: str = "") -> BaseModel:
    """The scenario's tables validated against the schema; ScenarioError lists every bad field."""
    try:
        return schema().model_validate(data)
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


def _control(c: BaseModel) -> Control:
    """[control]: the bound rule by name, the alphas (each its own folder), the law's parameters."""
    rules = names.names()["bound_rules"]
    if c.method is not None and c.method not in rules:
        raise ScenarioError(f"control.method: expected one of {', '.join(rules)}, got {c.method!r}")
    alphas = c.alphas if c.alphas is not None else [c.alpha if c.alpha is not None else names.default("alpha")]
    folders = [f"alpha_{a:g}" for a in alphas]  # each alpha of a sweep has its own folder
    if len(set(folders)) < len(folders):
        raise ScenarioError(f"control.alphas: two values share a folder ({', '.join(folders)}), got {alphas!r}")
    return Control(_given(c, "control"), alphas=[float(a) for a in alphas], zero_thrust=c.zero_thrust)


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
    control = _control(sf.control)
    f = sf.forces
    forces_cfg = ForceConfig(gravity_degree=f.gravity_degree,
                             gravity_order=f.gravity_degree if f.gravity_order is None else f.gravity_order,
                             sun=f.sun, moon=f.moon, srp=f.srp, cr=float(f.cr),
                             area_to_mass_m2pkg=float(f.area_to_mass_m2pkg), ephemeris=f.ephemeris)
    nav = sf.navigation
    if not nav.latency_s < control.period_s:
        raise ScenarioError(f"navigation.latency_s: less than one control period ({control.period_s:g} s), "
                            f"got {nav.latency_s!r}")
    flight = Flight(_given(sf.flight, "flight"))
    ft = sf.faults
    faults = Faults(seed=ft.seed, delay_s=float(ft.delay_s), restart_node_at_steps=sorted(ft.restart_node_at_steps),
                    **{k: float(getattr(ft, k)) for k in Faults.KINDS})
    truth = _truth(sf.truth, forces_cfg)
    if control.law == "box":
        _check_onboard_forces(forces_cfg)
    return Scenario(
        name=name, description=sf.description, epoch=epoch, duration_days=float(sf.duration_days),
        control=control, forces=forces_cfg, truth=truth,
        deviation_km=[float(x) for x in sf.initial.deviation_km],
        velocity_kmps=[float(x) for x in sf.initial.velocity_kmps],
        nav_pos_err_km=float(nav.pos_err_km), nav_vel_err_kmps=float(nav.vel_err_kmps),
        nav_latency_s=float(nav.latency_s), nav_seed=int(nav.seed), rtol=float(sf.integrator.rtol), plant_mode=sf.integrator.mode,
        flight=flight, faults=faults, path=path)


def _given(table: BaseModel, name: str) -> dict:
    """The flight parameters a [table] of the file gives, key -> value (numbers as floats), each
    within its declared range (the flight software's own, gss_params.h: the message is its)."""
    out = {}
    for p in names.scenario_params(name):
        key = p["scenario"].split(".", 1)[1]
        val = getattr(table, key)
        if val is None:
            continue
        if names.out_of_range(p, val):
            raise ScenarioError(f"{p['scenario']} [--{p['flag']}]: must be {p['must']}, got {val!r}")
        if p["kind"] == "number":
            val = float(val)
        elif p["kind"] == "triple":
            val = [float(x) for x in val]
        out[key] = val
    return out


PLANT_KEYS = ("gravity_degree", "gravity_order", "sun", "moon", "srp", "cr", "area_to_mass_m2pkg")


def _plant_forces(t: BaseModel, told: ForceConfig) -> ForceConfig | None:
    """The plant's own force model from [truth] (each switch or constant not given is the told
    one); None when it is the told one."""
    if not any(getattr(t, k) is not None for k in PLANT_KEYS):
        return None
    vals = {k: getattr(told, k) for k in PLANT_KEYS}
    vals.update({k: getattr(t, k) for k in PLANT_KEYS if getattr(t, k) is not None})
    if t.gravity_degree is not None and t.gravity_order is None:
        vals["gravity_order"] = min(told.gravity_order, t.gravity_degree)
    if vals["gravity_order"] > vals["gravity_degree"]:
        raise ScenarioError(f"truth.gravity_order: {vals['gravity_order']} above the plant's gravity_degree "
                            f"{vals['gravity_degree']}")
    forces = ForceConfig(**{**vals, "cr": float(vals["cr"]), "area_to_mass_m2pkg": float(vals["area_to_mass_m2pkg"])},
                         ephemeris=told.ephemeris)
    return None if forces == told else forces


def _truth(t: BaseModel, told: ForceConfig) -> Truth:
    """[truth]: the plant's own forces, the extra accelerations, the thrust error and the
    navigation errors."""
    nav = t.navigation
    return Truth(forces=_plant_forces(t, told), extra_accel_rtn_kmps2=[float(x) for x in t.extra_accel_rtn_kmps2],
                 random_walk_kmps2_per_sqrt_s=float(t.random_walk_kmps2_per_sqrt_s),
                 impulse_t_s=[float(x) for x in t.impulse_t_s],
                 impulse_dv_rtn_kmps=[[float(x) for x in dv] for dv in t.impulse_dv_rtn_kmps],
                 thrust_scale=float(t.thrust_scale), thrust_pointing_deg=float(t.thrust_pointing_deg), seed=int(t.seed),
                 navigation=NavTruth(model=nav.model, scale=float(nav.scale),
                                     bias_pos_km=[float(x) for x in nav.bias_pos_km],
                                     bias_vel_kmps=[float(x) for x in nav.bias_vel_kmps],
                                     correlation_time_s=float(nav.correlation_time_s)))


def _check_onboard_forces(told: ForceConfig) -> None:
    """Under the box law [forces] is what the onboard model flies (EGM96 4x4, the Sun, the Moon; SRP
    as [forces] says): a [forces] without one of them would have the plant fly without a force the
    flight software models, silently. Such a plant is a truth the flight is not told: [truth]."""
    for key, want in ONBOARD_FORCES.items():
        got = getattr(told, key)
        if got != want:
            raise ScenarioError(
                f"forces.{key}: must be {str(want).lower()} under the box law, got {str(got).lower()}: [forces] is "
                f"what the flight software's onboard model flies (EGM96 4x4, the Sun and the Moon; SRP as "
                f"[forces] says); a plant without it is a truth the flight is not told: keep [forces] and set "
                f"truth.{key} = {str(got).lower()}")
