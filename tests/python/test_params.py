"""The parameter declarations (fsw/include/gss_params.h) reach every consumer: the command line's
flags, help and messages, gss-design --names, the scenario schema, the node's command line and
the scenario field a refusal names. The flight software's own check of each declared range is
tests/unit/test_params.c."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import BOX_FORCES

from gsscommon import names
from sil import scenario
from sil.node_process import flag_fields, node_command

ROOT = Path(__file__).resolve().parents[2]
GSS_DESIGN = ROOT / "build" / "bin" / "gss-design"
PARAMS = names.params()


def design(*args):
    return subprocess.run([str(GSS_DESIGN), *args], capture_output=True, text=True, timeout=120)


def test_names_json_declares_every_flag_with_unit_range_and_default():
    fresh = json.loads(design("--names").stdout)
    assert fresh["params"] == PARAMS  # build/gss_names.json is what gss-design prints
    flags = [p["flag"] for p in PARAMS]
    assert len(flags) == len(set(flags)) and set(flags) == set(fresh["defaults"])
    for p in PARAMS:
        assert p["kind"] in ("number", "triple", "count", "rule", "law") and p["help"]
        assert p["law"] in ("any", "box") and p["status"] in fresh["statuses"]
        assert p["default"] == fresh["defaults"][p["flag"]]
        if p["kind"] in ("number", "triple", "count"):
            assert p["max"] is None or p["min"] <= p["max"]
    # spot values from their sources: the paper's alpha interval, the Sun and Moon series' epochs
    assert (names.param("alpha")["min"], names.param("alpha")["max"]) == (0.8, 1.2)
    assert (names.param("epoch-jd-tt")["min"], names.param("epoch-jd-tt")["max"]) == (2415020.0, 2488070.0)
    assert names.param("q-kmps2")["unit"] == "km/s^2" and names.param("q-kmps2")["min_open"]


def test_help_shows_each_flag_with_its_unit_and_range():
    text = design("--help").stdout
    for p in PARAMS:
        line = next((ln for ln in text.splitlines() if ln.strip().startswith("--" + p["flag"] + " ")), None)
        assert line is not None, p["flag"]
        if p["kind"] in ("number", "triple") and p["unit"]:
            assert p["unit"] in line, line
    assert "[2451545]" in text  # the epoch as a date number, not 2.45154e+06


@pytest.mark.parametrize("flag, value, needle", [
    ("--plan-fraction", "2", "--plan-fraction: must be within [0.01, 0.99], got 2"),
    ("--alpha", "0.5", "--alpha: must be within [0.8, 1.2], got 0.5"),
    ("--max-propagated-cycles", "0", "--max-propagated-cycles: must be a whole number within 1..1000, got 0"),
    ("--q-kmps2", "0", "--q-kmps2: must be within (0, 0.001] km/s^2, got 0"),
    ("--umax-kmps2", "10", "--umax-kmps2: must be within (0, 0.01] km/s^2, got 10"),
    ("--incl-max-deg", "2", "--incl-max-deg: must be within [0.0001, 1] deg, got 2"),
    ("--theta0-rad", "101", "--theta0-rad: must be within [-100, 100] rad, got 101"),
])
def test_a_value_outside_its_range_is_refused_naming_the_flag(flag, value, needle):
    extra = ["--law", "box", "--max-fix-age-s", "0"] if names.param(flag[2:])["law"] == "box" else []
    proc = design(*extra, flag, value)
    assert proc.returncode == 2 and needle in proc.stderr, proc.stderr


def test_the_scenario_schema_and_the_node_know_every_parameter(tmp_path):
    control = scenario.schema().model_fields["control"].annotation.model_fields
    flight = scenario.schema().model_fields["flight"].annotation.model_fields
    for p in PARAMS:
        table, _, key = p["scenario"].partition(".")
        if table == "control":
            assert key in control, p["flag"]
        elif table == "flight":
            assert key in flight, p["flag"]
        if p["scenario"]:
            assert flag_fields()["--" + p["flag"]].startswith(p["scenario"])
    # a box-law parameter given in a scenario reaches the node's command line
    path = tmp_path / "pf.toml"
    path.write_text('name = "pf"\n[control]\nlaw = "box"\numax_kmps2 = 1e-7\nplan_fraction = 0.5\n' + BOX_FORCES)
    sc = scenario.load(path)
    cmd = node_command(sc, 1.0)
    assert cmd[cmd.index("--plan-fraction") + 1] == "0.5" and cmd[cmd.index("--law") + 1] == "box"
    # and not under the paper's law, where no box-law flag is passed
    path.write_text('name = "pf"\n[control]\nplan_fraction = 0.5\n')
    assert "--plan-fraction" not in node_command(scenario.load(path), 1.0)


@pytest.mark.parametrize("table, line, needle", [
    ("control", "period_s = 0.0", "control.period_s [--period-s]: must be > 0 s, got 0.0"),
    ("control", "q_kmps2 = 1.0", "control.q_kmps2 [--q-kmps2]: must be within (0, 0.001] km/s^2, got 1.0"),
    ("control", "s_per_s = [1e-4, -1e-4, 1e-4]", "control.s_per_s [--s]: must be > 0 1/s"),
    ("flight", "max_propagated_cycles = 1001", "flight.max_propagated_cycles [--max-propagated-cycles]: "
     "must be a whole number within 1..1000, got 1001"),
])
def test_the_scenario_checks_each_parameter_against_its_declaration(tmp_path, table, line, needle):
    """Before anything runs (a campaign's draws too): the declared range with the flight
    software's wording, the field named, not another field blamed (a zero period used to be
    reported as navigation.latency_s's)."""
    path = tmp_path / "r.toml"
    path.write_text(f'name = "r"\n[{table}]\n{line}\n')
    with pytest.raises(scenario.ScenarioError) as err:
        scenario.load(path)
    assert needle in str(err.value)


def test_a_scenario_value_out_of_range_is_refused_naming_its_field(tmp_path):
    path = tmp_path / "pf.toml"
    path.write_text('name = "pf"\n[control]\nlaw = "box"\numax_kmps2 = 1e-7\nplan_fraction = 1.5\n'
                    '[flight]\nmax_fix_age_s = 0.0\n' + BOX_FORCES)
    proc = subprocess.run([sys.executable, "-m", "sil.run", "--scenario", str(path), "--out", str(tmp_path / "o"),
                           "--quiet"], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and "control.plan_fraction [--plan-fraction]: must be within [0.01, 0.99]" \
        in proc.stderr, proc.stderr
