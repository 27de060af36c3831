"""Statistical Lyapunov synthesis (seed 002, tools/lyapunov_synth)."""
from __future__ import annotations

import itertools
import json
import subprocess
import sys

import mpmath
import numpy as np
import pytest
import scipy.linalg
from conftest import ROOT, design_json

from tools.lyapunov_synth import condor, geo
from tools.lyapunov_synth.problem import (
    Factor,
    Problem,
    ProblemError,
    coefficients_of,
    design_matrices,
    form_matrix,
    j_st,
    sample,
    sequential_euler,
)
from tools.lyapunov_synth.synth import lp_margin, synth_lp, synth_statistical


@pytest.fixture(scope="module")
def condor_design():
    prob = condor.problem()
    return design_matrices(prob, sample(prob, seed=1, quiet=True))


def test_lp_certifies_condor(condor_design):
    res = synth_lp(condor_design)
    assert j_st(condor_design, res["coefficients"]) == 0.0
    assert res["delta"] > 0.0
    # The zero form violates v > 0 everywhere: J_st = N = 93, the paper's starting value.
    assert j_st(condor_design, np.zeros(10)) == 93.0


def test_statistical_reaches_zero_within_budget(condor_design):
    res = synth_statistical(condor_design, quiet=True)  # documented defaults: 300 generations
    assert res["J"] == 0.0
    assert j_st(condor_design, res["coefficients"]) == 0.0
    assert res["solver"]["generations"] <= 300
    assert res["solver"]["evaluations"] <= res["solver"]["budget_evaluations"]
    assert np.all(np.abs(res["coefficients"]) <= 1e6)


def linear_problem():
    """dx/dt = A x, A = [[-1, 2], [-2, -1]]: v = |x|^2 has dv/dt = 2 x^T A x = -2 |x|^2 (known)."""
    a = np.array([[-1.0, 2.0], [-2.0, -1.0]])
    return Problem(name="linear", state_names=["x1", "x2"], state_units=["-", "-"],
                   rhs=lambda _t, x, _w: a @ x, initial_state=lambda w: np.asarray(w, dtype=float),
                   factors=[Factor("x10", -1.0, 1.0), Factor("x20", 0.5, 1.0)], x_bar=[1.0, 1.0],
                   duration_s=3.0, dt_s=0.1, trajectories=12)


def test_linear_system_known_lyapunov_function():
    prob = linear_problem()
    s = sample(prob, seed=3, quiet=True)
    d = design_matrices(prob, s)
    known = np.array([1.0, 1.0, 0.0])  # x1^2 + x2^2 (squares first, then x1 x2)
    assert j_st(d, known) == 0.0
    # Its margin in closed form: v rows give (x1^2 + x2^2) / (x1^2 + x2^2 + |x1 x2|); dv/dt rows
    # give 2 |x|^2 / (|2 x1 dx1| + |2 x2 dx2| + |dx1 x2 + x1 dx2|) with dx = A x.
    x = s.x.reshape(-1, 2)
    dx = s.dxdt.reshape(-1, 2)
    n2 = (x ** 2).sum(axis=1)
    m_v = n2 / (n2 + np.abs(x[:, 0] * x[:, 1]))
    m_d = 2.0 * n2 / (np.abs(2 * x[:, 0] * dx[:, 0]) + np.abs(2 * x[:, 1] * dx[:, 1])
                      + np.abs(dx[:, 0] * x[:, 1] + x[:, 0] * dx[:, 1]))
    assert lp_margin(d, known) == pytest.approx(min(m_v.min(), m_d.min()), rel=1e-12)
    lp = synth_lp(d)
    assert j_st(d, lp["coefficients"]) == 0.0
    # The LP maximizes the margin, so it is at least the known form's (HiGHS feasibility 1e-7).
    assert lp["delta"] >= lp_margin(d, known) - 1e-7
    st = synth_statistical(d, quiet=True)
    assert st["J"] == 0.0
    assert j_st(d, st["coefficients"]) == 0.0


def test_require_pd_gives_definite_forms():
    prob = linear_problem()
    d = design_matrices(prob, sample(prob, seed=4, quiet=True))
    sdp = synth_lp(d, require_pd=True)
    assert sdp["delta"] > 0.0
    assert np.linalg.eigvalsh(form_matrix(sdp["coefficients"], d.pairs, 2))[0] > 0.0
    st = synth_statistical(d, require_pd=True, quiet=True)
    assert st["J"] == 0.0
    assert np.linalg.eigvalsh(form_matrix(st["coefficients"], d.pairs, 2))[0] >= 0.0


@pytest.mark.parametrize("field,change,needle", [
    ("factors", [Factor("x10", 1.0, 1.0), Factor("x20", 0.5, 1.0)], "factors[0] (x10) has an empty range"),
    ("factors", [Factor("x10", 2.0, -1.0), Factor("x20", 0.5, 1.0)], "empty range"),
    ("factors", [Factor("x10", -1.0, float("inf")), Factor("x20", 0.5, 1.0)], "factors[0] (x10) high must be finite"),
    ("factors", [], "factors must not be empty"),
    ("dt_s", 0.0, "dt_s must be > 0"),
    ("dt_s", -1.0, "dt_s must be > 0"),
    ("dt_s", float("nan"), "dt_s must be finite"),
    ("duration_s", 0.05, "duration_s (0.05) must be >= dt_s"),
    ("x_bar", [1.0, 0.0], "x_bar[1] (x2) must be > 0"),
    ("x_bar", [1.0, float("nan")], "x_bar must be finite"),
    ("trajectories", 0, "trajectories must be an integer >= 1"),
    ("integrator", "rk4", "integrator must be one of"),
])
def test_bad_problem_definitions(field, change, needle):
    prob = linear_problem()
    setattr(prob, field, change)
    with pytest.raises(ProblemError) as err:
        prob.validate()
    assert needle in str(err.value)


def test_nonfinite_initial_state_is_rejected():
    prob = linear_problem()
    prob.initial_state = lambda w: np.array([np.nan, 1.0])
    with pytest.raises(ProblemError, match="initial_state"):
        prob.validate()


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "tools.lyapunov_synth", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=600)


@pytest.mark.parametrize("args,needle", [
    (["condor", "--dt-s", "0"], "--dt-s must be > 0"),
    (["condor", "--trajectories", "0"], "--trajectories must be >= 1"),
    (["condor", "--c", "-1"], "--c must be >= 0"),
    (["condor", "--c", "nan"], "--c must be finite"),
    (["condor", "--duration-s", "5"], "duration_s (5.0) must be >= dt_s (14.0)"),
])
def test_cli_rejects_bad_input(tmp_path, args, needle):
    proc = run_cli(*args, "--json", str(tmp_path / "x.json"), "--quiet")
    assert proc.returncode == 2
    assert needle in proc.stderr
    assert not (tmp_path / "x.json").exists()


def test_cli_condor_json(tmp_path):
    out = tmp_path / "c.json"
    proc = run_cli("condor", "--method", "lp", "--trajectories", "10", "--json", str(out), "--quiet")
    assert proc.returncode == 0, proc.stderr
    d = json.loads(out.read_text())
    assert len(d["coefficients"]) == 10
    assert d["c"] == condor.C_DEFAULT_PER_M
    assert d["J_initial"] == 93.0 and d["J_final"] == 0.0
    assert d["grid"] == {"duration_s": 1300.0, "dt_s": 14.0, "N": 93, "t_first_s": 0.0, "t_last_s": 1288.0}
    assert set(d["nondimensionalization"]) == {"xi", "r", "V", "w"}
    assert d["nondimensionalization"]["r"]["x_bar"] == 6872000.0
    assert 0.0 <= d["out_of_sample"]["violation_rate"] <= 1.0
    assert d["wall_time_s"] > 0.0 and "evidence, not proof" in d["caveat"]
    # The JSON's numbers are consistent with an independent evaluation of eq. (9) on a state.
    x = np.array(condor.PAPER_TABLE3[0][1:5])
    xh = x / np.array(condor.X_BAR)
    mono = [xh[0]**2, xh[1]**2, xh[2]**2, xh[3]**2, xh[0]*xh[1], xh[0]*xh[2], xh[0]*xh[3], xh[1]*xh[2],
            xh[2]*xh[3], xh[1]*xh[3]]
    assert condor.v_of(d["coefficients"], x) == pytest.approx(float(np.dot(d["coefficients"], mono)), rel=1e-12)


def test_table3_reproduced_by_sequential_euler():
    """Seed 002's Table 3 (published) from its first row: eq. (8), sequential Euler at 14 s.
    Tolerance: the spread of the end state over the 16 corners of the rounding box of the printed
    first row (half a unit of each last printed digit), plus half a unit of the printed end."""
    rows = condor.PAPER_TABLE3
    prob = condor.problem()
    x0 = np.array(rows[0][1:5])
    half = np.array([0.5e-4, 0.5, 0.5e-3, 0.5e-9])
    steps = int(round((rows[-1][0] - rows[0][0]) / 14.0))
    grid = 14.0 * np.arange(steps + 1)
    nominal = sequential_euler(prob, x0, x0, grid)[-1]
    spread = np.zeros(4)
    for signs in itertools.product((-1.0, 1.0), repeat=4):
        x = x0 + np.array(signs) * half
        spread = np.maximum(spread, np.abs(sequential_euler(prob, x, x, grid)[-1] - nominal))
    assert np.all(np.abs(nominal - np.array(rows[-1][1:5])) <= spread + half)


def test_geo_rhs_matches_high_precision_eq5():
    """The cancellation-free deviation dynamics against eq. (5) evaluated with 40 digits."""
    prob = geo.problem()
    mpmath.mp.dps = 40
    lam = mpmath.radians(geo.LAMBDA_DEG)
    mu = mpmath.mpf(geo.MU_KM3PS2)
    eps = mpmath.mpf(geo.RATE_RADPS)
    rs = (mu / eps**2) ** (mpmath.mpf(1) / 3)
    for z in ([100.0, 200.0, 300.0, 0.0, 0.0, 0.0], [1e-6, -2e-6, 3e-7, 1e-9, 2e-9, -1e-9],
              [-250.0, 40.0, -5.0, 0.02, -0.01, 0.003]):
        f = prob.rhs(0.0, np.array(z), np.array([1.0, 0.0, 0.0, 0.0]))
        u = geo.gain_eq22(geo.LAMBDA_DEG, geo.S_PER_S, geo.TAU_S, 1.0) @ np.array(z)
        r = [rs * mpmath.cos(lam) + z[0], rs * mpmath.sin(lam) + z[1], mpmath.mpf(z[2])]
        v = [mpmath.mpf(c) for c in z[3:]]
        rho3 = mpmath.sqrt(sum(c * c for c in r)) ** 3
        # r'' = -2 w x v - w x (w x r) - mu r / rho^3, w = (0, 0, eps)
        acc = [2 * eps * v[1] + eps**2 * r[0] - mu * r[0] / rho3,
               -2 * eps * v[0] + eps**2 * r[1] - mu * r[1] / rho3,
               -mu * r[2] / rho3]
        ref = np.array([float(a) for a in acc]) + u
        # 1e-12 relative: rounding of the float64 evaluation (a few ulp of each term of similar size).
        assert np.abs(f[3:] - ref).max() <= 1e-12 * np.abs(ref).max()
        assert np.array_equal(f[:3], np.array(z[3:]))


def test_flight_p_solves_lyapunov_and_certifies_geo_samples():
    d = design_json()
    a_c = np.array(d["closed_loop"]["A_C"])
    p = np.array(d["closed_loop"]["P_lyapunov_C_identity"])
    ref = scipy.linalg.solve_continuous_lyapunov(a_c.T, -np.eye(6))  # independent (Bartels-Stewart)
    assert np.abs(p - ref).max() <= 1e-9 * np.abs(ref).max()
    prob = geo.problem(trajectories=8)
    des = design_matrices(prob, sample(prob, seed=5, quiet=True))
    p_hat = geo.flight_p_nondimensional(d)
    a_p = coefficients_of(p_hat, des.pairs)
    assert j_st(des, a_p) == 0.0
    lp = synth_lp(des)
    assert j_st(des, lp["coefficients"]) == 0.0
    assert lp["delta"] >= lp_margin(des, a_p) - 1e-7  # the LP optimum dominates any feasible form


def test_report_quick(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "tools.lyapunov_synth.report", "--out", str(tmp_path),
                           "--quick", "--quiet"], cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr
    text = (tmp_path / "report.md").read_text()
    assert "| condor_lp | 93 → 0 |" in text
    for name in ("condor_lp", "condor_statistical", "geo_lp", "geo_statistical_pd"):
        assert (tmp_path / f"{name}.png").stat().st_size > 10000
        assert json.loads((tmp_path / f"{name}.json").read_text())["problem"] in ("condor", "geo")


def test_form_matrix_and_coefficients_round_trip():
    """v = x^T B x for the coefficient vector, and back: an independent evaluation at random x."""
    rng = np.random.default_rng(9)
    prob = geo.problem()
    pairs = prob.monomials()
    a = rng.normal(size=len(pairs))
    b = form_matrix(a, pairs, 6)
    assert np.allclose(b, b.T)
    assert np.allclose(coefficients_of(b, pairs), a, rtol=0, atol=1e-15)
    for _ in range(5):
        x = rng.normal(size=6)
        direct = sum(c * x[i] * x[j] for c, (i, j) in zip(a, pairs, strict=True))
        assert x @ b @ x == pytest.approx(direct, rel=1e-12)


def _out(j_final=0.0, fresh_violations=0, pd=True, require_pd=False):
    return {"J_final": j_final, "require_pd": require_pd, "positive_definite": pd,
            "form_eigenvalues": [1.0, 2.0] if pd else [-0.5, 2.0],
            "fit": {"violations": int(j_final), "points": 100},
            "out_of_sample": {"violations": fresh_violations, "points": 100}}


def test_verdict_words_match_what_was_shown():
    from tools.lyapunov_synth.cli import verdict
    ok = verdict(_out())
    assert ok["certified"] and ok["text"].startswith("CERTIFIED ON THE SAMPLES") and "NOT positive" not in ok["text"]
    not_pd = verdict(_out(pd=False))  # certified on the samples, but the words say what is missing
    assert not_pd["certified"] and "NOT positive definite" in not_pd["text"] and "sampled region only" in not_pd["text"]
    fresh = verdict(_out(fresh_violations=3))
    assert not fresh["certified"] and "3 of 100 points of fresh trajectories" in fresh["text"]
    assert fresh["text"].startswith("NOT CERTIFIED")
    samples = verdict(_out(j_final=4.0))
    assert not samples["certified"] and "4 of 100 synthesis points" in samples["text"]
    asked = verdict(_out(pd=False, require_pd=True))
    assert not asked["certified"] and "--require-pd asked for one" in asked["text"]


def test_cli_exit_status_follows_the_verdict_and_quiet_keeps_it(tmp_path):
    out = tmp_path / "c.json"
    proc = run_cli("condor", "--method", "lp", "--trajectories", "10", "--json", str(out), "--quiet")
    d = json.loads(out.read_text())
    assert proc.returncode == (0 if d["verdict"]["certified"] else 1)
    assert proc.stdout.strip() == d["verdict"]["text"]  # --quiet hides the progress, not the result
    assert "%" not in proc.stderr  # and no progress lines


@pytest.mark.parametrize("where, needle", [("dir", "is a folder"), ("below_file", "which is a file")])
def test_cli_json_path_errors_exit_2(tmp_path, where, needle):
    (tmp_path / "f").write_text("x")
    target = tmp_path if where == "dir" else tmp_path / "f" / "x.json"
    proc = run_cli("condor", "--trajectories", "2", "--json", str(target), "--quiet")
    assert proc.returncode == 2 and needle in proc.stderr and "Traceback" not in proc.stderr
