"""The C side's names and defaults, read from what the C code emits (`gss-design --names`, written
to build/gss_names.json by `make`): status names by value, flight modes, degradation flags, bound
rules, output names, every flag's default and every flag's declaration (fsw/include/gss_params.h:
field, kind, unit, range, status, law, help, rule, scenario key). Nothing here is copied from the
C sources."""
from __future__ import annotations

import functools
import json
import math
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NAMES_JSON = ROOT / "build" / "gss_names.json"


class NamesUnavailable(RuntimeError):
    """The C tools are not built yet."""


@functools.lru_cache(maxsize=1)
def names() -> dict:
    """The names and defaults of the C side (cached), from build/gss_names.json (make writes it
    from gss-design --names, and rewrites it whenever gss-design is rebuilt)."""
    if not NAMES_JSON.exists():
        raise NamesUnavailable(f"{NAMES_JSON} is missing: run `make` first")
    return json.loads(NAMES_JSON.read_text())


def status_name(value: int) -> str:
    """gss_status_name() of a status value ("unknown" outside the enum, as in C)."""
    s = names()["statuses"]
    return s[value] if 0 <= value < len(s) else "unknown"


def mode_name(value: int) -> str:
    m = names()["modes"]
    return m[value] if 0 <= value < len(m) else "unknown"


def degraded_flag_names(bits: int) -> list[str]:
    """The GSS_DEG_* flags set in bits, by name."""
    return [name for name, bit in names()["degraded_flags"].items() if bits & bit]


def default(flag: str):
    """The default of a shared flag, e.g. default("period-s") (gss_flight_config_default)."""
    return names()["defaults"][flag]


def params() -> list[dict]:
    """Every configuration parameter's declaration (gss_params.h), in the flags' order: flag,
    field, kind (number, triple, count, rule, law), unit, min, max (None: unbounded), min_open,
    status, law ("any" or "box"), help, rule, must (the range as the messages say it),
    scenario (the scenario key that sets it, or ""), default."""
    return names()["params"]


def param(flag: str) -> dict:
    """The declaration of one flag (without "--"), e.g. param("q-kmps2")."""
    for p in params():
        if p["flag"] == flag:
            return p
    raise KeyError(f"no flight parameter --{flag}")


def scenario_params(table: str) -> list[dict]:
    """The parameters a scenario's [table] sets (their scenario key is "table.key")."""
    return [p for p in params() if p["scenario"].startswith(table + ".")]


def flag_text(value) -> str:
    """A parameter's value on a command line: numbers exactly (repr), a triple comma-separated,
    a name as it is."""
    if isinstance(value, (list, tuple)):
        return ",".join(repr(float(x)) for x in value)
    if isinstance(value, str):
        return value
    return repr(value)


def out_of_range(p: dict, value) -> bool:
    """A value outside the parameter's declared range (its kind number, triple or count), the same
    test as the flight software's (gss_param_check.h): above min (min_open) or at least min, at
    most max."""
    if p["kind"] not in ("number", "triple", "count"):
        return False
    values = value if isinstance(value, (list, tuple)) else [value]
    lo, hi = p["min"], p["max"]
    return any(not math.isfinite(x) or (x <= lo if p["min_open"] else x < lo) or (hi is not None and x > hi)
               for x in values)
