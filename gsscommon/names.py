"""The C side's names and defaults, read from what the C code emits (`gss-design --names`, written
to build/gss_names.json by `make`): status names by value, flight modes, degradation flags, bound
rules, output names, and every flag's default. Nothing here is copied from the C sources."""
from __future__ import annotations

import functools
import json
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
GSS_DESIGN = ROOT / "build" / "bin" / "gss-design"
NAMES_JSON = ROOT / "build" / "gss_names.json"


class NamesUnavailable(RuntimeError):
    """The C tools are not built yet."""


@functools.lru_cache(maxsize=1)
def names() -> dict:
    """The names and defaults of the C side (cached). Reads build/gss_names.json, or asks
    gss-design --names when the file is older than the binary or missing."""
    if NAMES_JSON.exists() and (not GSS_DESIGN.exists() or NAMES_JSON.stat().st_mtime >= GSS_DESIGN.stat().st_mtime):
        return json.loads(NAMES_JSON.read_text())
    if not GSS_DESIGN.exists():
        raise NamesUnavailable(f"{GSS_DESIGN} is missing: run `make` first")
    out = subprocess.run([str(GSS_DESIGN), "--names"], capture_output=True, text=True, timeout=60, check=True)
    return json.loads(out.stdout)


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
