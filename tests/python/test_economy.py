"""The box law in the SIL (short: the year is `make sil SCENARIO=station_keeping_1y`, its figures
in docs/economy.md): the guarantee about the onboard reference holds, the box is kept, the
thrust limit is respected, and the economy figures of summary.json are consistent."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT
from test_sil import run_sil


@pytest.fixture(scope="module")
def box_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("economy")
    return run_sil(tmp, "box", "--scenario", "sil/scenarios/station_keeping_1y.toml", "--duration-days", "3")


def test_box_law_keeps_its_guarantee(box_run):
    proc, out, s = box_run
    assert proc.returncode == 0, proc.stderr
    assert s["law"] == "box" and s["steps"] == 3 * 1440
    # the residual never above the q the bound assumes, the true state never outside the set
    assert s["steps_with_f_above_bound"] == 0
    assert s["outside_onboard_ellipsoid"] == 0
    assert s["bound"]["true_state_outside_guaranteed_intervals"] == {"single": 0, "tight": 0}
    # guaranteed from the SAFE exit (3 usable fixes) on
    assert s["guaranteed_steps"] >= s["steps"] - 3
    assert s["saturated_steps"] == 0
    assert s["max_thrust_kmps2"] <= s["thrust_limit_kmps2"]


def test_box_law_stays_in_the_box(box_run):
    _, out, s = box_run
    assert s["inside_allocated_box"]
    assert s["max_longitude_error_deg"] < s["box_allocated_deg"]["longitude"]
    assert s["max_latitude_error_deg"] < s["box_allocated_deg"]["latitude"]
    # the guaranteed box covers the true geography it claims, and is inside the allocated box
    for k in ("longitude", "latitude"):
        assert s[f"max_{k}_error_deg"] <= s["guaranteed_box_deg"][k] <= s["box_allocated_deg"][k]
    # the residual's part is metres-scale (~0.8 km is 1e-3 deg at GEO): the box is the reference's
    assert s["guaranteed_box_parts"]["longitude"]["residual_half_width_deg"] < 1e-3
    assert (out / "economy.png").stat().st_size > 10000


def test_economy_figures_are_consistent(box_run):
    _, _, s = box_run
    assert s["delta_v_min_mps_per_year"] > 40.0  # the plant's minimum at 45 deg E: ~52 m/s per year
    assert s["delta_v_ratio"] == pytest.approx(s["delta_v_mps_per_year"] / s["delta_v_min_mps_per_year"], rel=1e-12)
    # the rate from the trajectory's own commands (trajectory.csv, written independently)
    traj = np.genfromtxt(ROOT / s["out"] / "trajectory.csv", delimiter=",", names=True)
    u = np.column_stack([traj["ux_kmps2"], traj["uy_kmps2"], traj["uz_kmps2"]])
    dv_year = np.sum(np.linalg.norm(u, axis=1)) * s["period_s"] * 1e3 * 365.25 * 86400.0 / s["simulated_s"]
    assert s["delta_v_mps_per_year"] == pytest.approx(dv_year, rel=1e-9)  # the CSV's 12 digits
    assert s["delta_v_axes_mps_per_year"]["north"] == pytest.approx(
        np.sum(np.abs(u[:, 2])) * s["period_s"] * 1e3 * 365.25 * 86400.0 / s["simulated_s"], rel=1e-9)
    # the report says it
    report = (ROOT / s["out"] / "report.md").read_text()
    assert "Box law" in report and f"{s['delta_v_ratio']:.3f} x" in report


@pytest.mark.parametrize("line, needle", [
    ('law = "boxy"', "control.law"),
    ("box_lon_deg = -1.0", "control.box_lon_deg"),
])
def test_bad_box_fields_are_rejected(tmp_path, line, needle):
    text = (ROOT / "sil/scenarios/station_keeping_1y.toml").read_text()
    key = line.split(" = ")[0]
    text = "\n".join(line if ln.startswith(key + " ") else ln for ln in text.splitlines())
    path = tmp_path / "bad.toml"
    path.write_text(text)
    proc = subprocess.run([sys.executable, "-m", "sil.run", "--scenario", str(path), "--quiet"], cwd=ROOT,
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and needle in proc.stderr


def test_economy_table_rows_are_the_scenario_changed_as_named(tmp_path):
    """tools/economy_table.py's scenarios: station_keeping_1y with only the row's station, alpha
    and (for the comparison) law changed; the paper's law row has no box fields."""
    from sil.scenario import load
    from tools.economy_table import ROWS, scenario_text
    base = load(ROOT / "sil/scenarios/station_keeping_1y.toml")
    for i, (_, lam, alpha, law) in enumerate(ROWS):
        path = tmp_path / f"row{i}.toml"
        path.write_text(scenario_text(lam, alpha, law))
        sc = load(path)
        assert (sc.control.lambda_deg, sc.control.alphas, sc.control.law) == (lam, [alpha], law)
        assert sc.forces == base.forces and sc.duration_days == base.duration_days
        assert sc.control.umax_kmps2 == base.control.umax_kmps2 == 1e-7
        if law == "paper":
            assert sc.control.q_kmps2 == 2e-8 and sc.flight.max_dev_pos_km is None
        else:
            assert sc.control.q_kmps2 == base.control.q_kmps2 and sc.flight == base.flight
    bad = subprocess.run([sys.executable, "-m", "tools.economy_table", "--days", "0"], cwd=ROOT,
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "--days" in bad.stderr


def test_box_law_guarantee_survives_faults_and_navigation_noise(tmp_path):
    """Adversarial: the box law for 2 days under the faults of faults_1d (drops, duplicates,
    corruption, delays, reordering, invalid fixes, a node restart mid-run, which restarts the
    reference) and navigation errors at their declared bounds (1 m, 1 mm/s, uniform per axis):
    the true state is never outside the guaranteed set on a guaranteed step, no command is above
    the thrust limit, the box holds."""
    text = (ROOT / "sil/scenarios/station_keeping_1y.toml").read_text()
    text += ("\n[navigation]\npos_err_km = 0.001\nvel_err_kmps = 1e-6\n\n"
             "[faults]\nseed = 11\ndrop = 0.01\nduplicate = 0.01\ncorrupt = 0.005\ndelay = 0.005\n"
             "reorder = 0.005\ninvalid = 0.005\ndelay_s = 0.05\nrestart_node_at_steps = [1500]\n")
    path = tmp_path / "box_faults.toml"
    path.write_text(text)
    proc, out, s = run_sil(tmp_path, "box_faults", "--scenario", str(path), "--duration-days", "2")
    assert proc.returncode == 0, proc.stderr
    assert s["crashes"] == 0 and s["nonfinite_commands"] == 0 and not s["errors"]
    assert s["faults"]["restart"]["injected"] == 1 and s["faults"]["drop"]["injected"] > 0
    assert s["guaranteed_steps"] > 0.9 * s["steps"]
    assert s["outside_onboard_ellipsoid"] == 0
    assert s["bound"]["true_state_outside_guaranteed_intervals"] == {"single": 0, "tight": 0}
    assert s["max_thrust_kmps2"] <= s["thrust_limit_kmps2"] * (1 + 1e-12)
    assert s["inside_allocated_box"]


@pytest.mark.parametrize("section, key", [("control", "box_lon_dg"), ("control", "perod_s"), ("initial", "deviaton_km")])
def test_a_misspelt_control_or_initial_key_is_rejected(tmp_path, section, key):
    """A typo in the box law's keys (or any [control] / [initial] key) must not fly the defaults
    silently: the scenario is rejected naming the field."""
    text = (ROOT / "sil/scenarios/station_keeping_1y.toml").read_text()
    text = text.replace(f"[{section}]\n", f"[{section}]\n{key} = 0.04\n", 1)
    path = tmp_path / "typo.toml"
    path.write_text(text)
    proc = subprocess.run([sys.executable, "-m", "sil.run", "--scenario", str(path), "--quiet"], cwd=ROOT,
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and f"{section}.{key}: unknown field" in proc.stderr


def test_a_rerun_into_the_same_folder_leaves_no_stale_outputs(tmp_path):
    """A box-law run then a paper-law run into one folder: the second must not leave the first's
    economy.png (nor the paper's linear_residual.png after a box run) beside its own outputs."""
    proc, out, s = run_sil(tmp_path, "same", "--scenario", "sil/scenarios/station_keeping_1y.toml",
                           "--duration-days", "0.05")
    assert proc.returncode == 0 and (out / "economy.png").exists()
    proc = subprocess.run([sys.executable, "-m", "sil.run", "--quiet", "--out", str(out), "--scenario",
                           "sil/scenarios/paper.toml", "--duration-days", "0.05"], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert not (out / "economy.png").exists() and (out / "linear_residual.png").exists()
    proc, out, s = run_sil(tmp_path, "same", "--scenario", "sil/scenarios/station_keeping_1y.toml",
                           "--duration-days", "0.05")
    assert proc.returncode == 0 and not (out / "linear_residual.png").exists()


def test_box_law_residual_is_checked_against_q_itself(tmp_path):
    """With q below the onboard model's residual, the runner must see the assumption broken
    (steps above q), not hide it behind q_eff's linearization and navigation terms."""
    text = (ROOT / "sil/scenarios/station_keeping_1y.toml").read_text().replace("q_kmps2 = 1.6e-10", "q_kmps2 = 2e-12")
    path = tmp_path / "small_q.toml"
    path.write_text(text)
    proc, out, s = run_sil(tmp_path, "small_q", "--scenario", str(path), "--duration-days", "0.3")
    assert proc.returncode == 0, proc.stderr
    assert s["q_assumed_kmps2"] == 2e-12 < s["q_effective_kmps2"]
    assert s["steps_with_f_above_bound"] > 0 and s["first_step_f_above_bound"] is not None
