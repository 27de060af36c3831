"""What the SIL's plots and reports show, tested as data (issue: reports and plots a user can
trust): axis limits contain the data, shaded intervals match the mode log, report.md is
Markdown without Python reprs."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sil import report

ROOT = Path(__file__).resolve().parents[2]


def _runs(mask):
    """Runs of True as (first, last) indices, by a plain loop (independent of report.intervals)."""
    out, start = [], None
    for i, m in enumerate(mask):
        if m and start is None:
            start = i
        if not m and start is not None:
            out.append((start, i - 1))
            start = None
    if start is not None:
        out.append((start, len(mask) - 1))
    return out


def test_geographic_plot_data_synthetic():
    """A transient of 0.1 deg with a steady box of 0.0006 deg (the paper run's shape), a SAFE
    stretch, a gap without reply and a reset of the bound."""
    n, period = 600, 60.0
    t = np.arange(n) * period
    lon = 0.1 * np.exp(-t / 6000.0) - 0.0002
    lat = -0.05 * np.exp(-t / 9000.0)
    mode = np.zeros(n, dtype=int)
    mode[:30] = 1          # DEGRADED (outside the region)
    mode[200:204] = 2      # SAFE
    mode[300:302] = -1     # no reply
    guaranteed = mode == 0
    center = np.zeros((n, 9))
    half = np.full((n, 9), np.nan)
    half[guaranteed, 6] = np.abs(lon[guaranteed]) + 0.0006
    half[guaranteed, 7] = np.abs(lat[guaranteed]) + 0.001
    half[204, 6] = 5.0     # a reset: a huge bound for one step
    box = np.zeros(9)
    box[6], box[7] = 0.0006, 0.001
    meta = report.geographic_plot_data(t, lon, lat, mode, guaranteed, center, half, half, box, [200])
    for name, err, k in (("longitude", lon, 6), ("latitude", lat, 7)):
        lo, hi = meta[name]["ylim_deg"]
        assert lo <= err.min() and err.max() <= hi and hi >= box[k]   # every true error on the plot
        assert hi < 1.0          # the reset's 5 deg does not flatten the rest (clipped at 3x the data)
        assert meta[name]["outside_steps"] == 0
    for kind, mask in (("not_guaranteed", ~guaranteed), ("safe", mode == 2), ("no_reply", mode < 0)):
        want = [[t[a] / 3600.0, (t[b] + period) / 3600.0] for a, b in _runs(mask)]
        got = np.array(meta["shaded_h"][kind]).reshape(-1, 2)
        np.testing.assert_allclose(got, np.array(want).reshape(-1, 2), rtol=1e-12, err_msg=kind)
    assert meta["restarts_h"] == [200 * 60.0 / 3600.0]
    # a true state outside the interval is counted
    lon2 = lon.copy()
    lon2[400] = half[400, 6] * 1.5
    assert report.geographic_plot_data(t, lon2, lat, mode, guaranteed, center, half, half, box,
                                       [])["longitude"]["outside_steps"] == 1


@pytest.fixture(scope="module")
def faults_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("plots") / "faults"
    proc = subprocess.run([sys.executable, "-m", "sil.run", "--quiet", "--scenario", "sil/scenarios/faults_1d.toml",
                           "--duration-days", "0.5", "--out", str(out)], cwd=ROOT, capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, proc.stderr
    return out, json.loads((out / "summary.json").read_text())


def test_geographic_plot_of_a_faulty_run_matches_its_mode_log(faults_run):
    out, s = faults_run
    traj = np.genfromtxt(out / "trajectory.csv", delimiter=",", names=True)
    meta = s["plots"]["geographic_bounds"]
    th, mode, g = traj["t_s"] / 3600.0, traj["mode"].astype(int), traj["guaranteed"] > 0
    step_h = s["period_s"] / 3600.0
    for kind, mask in (("not_guaranteed", ~g), ("safe", mode == 2), ("no_reply", mode < 0)):
        want = [[th[a], th[b] + step_h] for a, b in _runs(mask)]
        got = np.array(meta["shaded_h"][kind]).reshape(-1, 2)
        # the CSV's times carry 12 digits: 1e-9 relative
        np.testing.assert_allclose(got, np.array(want).reshape(-1, 2), rtol=1e-9, atol=1e-12, err_msg=kind)
    assert len(meta["shaded_h"]["no_reply"]) > 0 and len(meta["shaded_h"]["safe"]) == 2  # start + restart
    for name, col in (("longitude", "lon_err_deg"), ("latitude", "lat_err_deg")):
        lo, hi = meta[name]["ylim_deg"]
        assert lo <= traj[col].min() and traj[col].max() <= hi
        assert hi >= s["guaranteed_box"][name]
    assert meta["restarts_h"] == pytest.approx([k * step_h for k in (700,)])  # faults_1d restarts at step 700
    assert (out / "geographic_bounds.png").stat().st_size > 20000


def test_report_is_markdown_not_python_reprs(faults_run):
    out, s = faults_run
    text = (out / "report.md").read_text()
    for bad in ("{'", "'}", "None", "[]"):
        assert bad not in text, bad
    assert "(This run: 0.5 of the scenario's 1 days, --duration-days.)" in text  # not "1 day" for half a day
    assert "against q_eff = " in text   # the paper's law: what its bound assumes is q_eff
    assert f"the last of {s['faults']['restart']['node_starts']} node instances" in text


def test_sweep_table_has_five_cells_per_row(tmp_path):
    out = tmp_path / "sweep"
    proc = subprocess.run([sys.executable, "-m", "sil.run", "--quiet", "--scenario", "sil/scenarios/paper_alpha.toml",
                           "--duration-days", "0.05", "--out", str(out)], cwd=ROOT, capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, proc.stderr
    rows = [ln for ln in (out / "report.md").read_text().splitlines() if ln.startswith("|")]
    for ln in rows:  # unescaped pipes split cells: count the separators that are not escaped
        cells = [c for c in ln.replace("\\|", "").strip("|").split("|")]
        assert len(cells) == 5, ln
    s = json.loads((out / "summary.json").read_text())
    assert s["complete"] is True and [r["alpha"] for r in s["runs"]] == [0.8, 1.0, 1.2]
    assert (out / "alpha_sweep.png").stat().st_size > 20000


def test_transient_of_a_box_law_run_is_not_set_by_its_zero_start(tmp_path):
    """A box-law run starts at the station (|Z| = 0 at t = 0): the log panel's axis was set by a
    1e-30 floor; its title said "closed-loop transient" for station keeping."""
    out = tmp_path / "box"
    proc = subprocess.run([sys.executable, "-m", "sil.run", "--quiet", "--scenario",
                           "sil/scenarios/station_keeping_1y.toml", "--duration-days", "1", "--out", str(out)],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    s = json.loads((out / "summary.json").read_text())
    tr = s["plots"]["transient"]
    assert "box law" in tr["title"] and "closed-loop transient" not in tr["title"]
    assert tr["z2_ylim"][0] > 1e-20  # set by the data, not by a floor under the zero at t = 0


def test_bounds_projection_limits_and_tight_box():
    from conftest import design_json

    from tools import bounds_report
    d = design_json()
    poly = np.array([[0.3, 0.0], [0.0, 0.7], [-0.3, 0.0], [0.0, -0.7]])
    lim = bounds_report.plot_limits(poly)
    assert lim >= 0.7 and lim == pytest.approx(1.35 * 0.7)  # one square frame for both axes
    hx, hy = bounds_report.tight_box(d, ["x", "y"])
    tight = d["bounds"]["methods"]["discrete_tight"]
    assert (hx, hy) == (tight["position_km"][0], tight["position_km"][1])
    assert bounds_report.tight_box(d, ["longitude", "latitude"]) == (tight["longitude_deg"], tight["latitude_deg"])


def test_bounds_ratio_is_never_rounded_to_a_sound_looking_1x():
    from tools import bounds_report
    assert bounds_report.ratio_text(0.99995).endswith("BELOW THE EXACT WORST CASE")  # ".3g" printed "1x"
    assert bounds_report.ratio_text(1.00003) == "1.000030x"
    assert bounds_report.ratio_text(1.079) == "1.08x"
