"""The two synthesis methods and the out-of-sample check.

statistical (the paper, eq. 7): minimize J_st over the coefficients in [-bound, bound]^P with
    scipy's differential evolution (a derivative-free global optimizer: J_st is piecewise
    constant, so gradients carry no information). Budget: maxiter (default 300) generations of a
    population of popsize (default 20) x P candidates, rounded up to a power of two by the Sobol
    initialization (256 for Condor-E's P = 10: at most 77,056 evaluations of J_st); seed 1 by
    default; no gradient polish; the search stops at the first generation whose best candidate
    has J_st = 0. Defaults: scipy's (mutation 0.5-1 dithered, recombination 0.7, best1bin).
lp: both conditions of eq. (3) are linear in the coefficients a, so maximize a margin delta:
        phi_n . a >= delta s_n,   psi_n . a <= -delta s'_n,   |a_p| <= 1,   delta <= 1,
    with s_n = ||phi_n||_1 and s'_n = ||psi_n||_1. Why this scaling: with the normalization
    max_p |a_p| <= 1, |phi_n . a| <= ||phi_n||_1, so delta is scale free (0 < delta <= 1), and
    delta is exactly the largest perturbation of the coefficients in the max norm that keeps every
    sampled condition satisfied: a robustness margin of the certificate, not a count. Samples
    with large and small |x^| weigh the same (the test is on signs). Solved with HiGHS (linprog).
    delta > 0 means J_st = 0 on the samples; delta <= 0 that no quadratic form satisfies all of
    them, and the LP then minimizes the worst normalized violation.
require_pd: for lp, also lambda_min(B) >= delta (B of v = x^T B x, max |a_p| <= 1), which makes
    it a semidefinite program, solved by cvxpy with the Clarabel interior-point solver. For the
    statistical method the search runs over the lower-triangular factor L of B = L L^T (as many
    variables as coefficients), so every candidate is positive semidefinite; a penalty on
    indefinite candidates instead leaves a flat objective, since almost no point of the
    coefficient box is definite.
"""
from __future__ import annotations

import time

import numpy as np
import scipy.optimize

from gsscommon.progress import progress
from tools.lyapunov_synth.problem import Design, ProblemError, form_matrix, j_st, violations

CAVEAT = ("A sampled certificate is evidence, not proof: v > 0 and dv/dt <= 0 were checked at the "
          "sampled points of the sampled trajectories only; between samples, for other factor "
          "values and outside the simulated time the conditions are not established.")


def _rows(design: Design):
    p = design.phi.reshape(-1, design.phi.shape[-1])
    q = design.psi.reshape(-1, design.psi.shape[-1])
    sp = np.abs(p).sum(axis=1)
    sq = np.abs(q).sum(axis=1)
    return p, q, sp, sq


def lp_margin(design: Design, coefficients: np.ndarray) -> float:
    """delta of a given coefficient vector, normalized to max |a_p| = 1 (the LP's objective)."""
    a = np.asarray(coefficients, dtype=float)
    scale = np.abs(a).max()
    if not scale > 0.0:
        return -np.inf
    a = a / scale
    p, q, sp, sq = _rows(design)
    with np.errstate(divide="ignore", invalid="ignore"):
        m1 = np.where(sp > 0.0, (p @ a) / sp, -np.inf)
        m2 = np.where(sq > 0.0, -(q @ a) / sq, np.inf)
    return float(min(m1.min(), m2.min(), 1.0))


def synth_lp(design: Design, require_pd: bool = False) -> dict:
    """Maximize the normalized margin (module docstring). Returns coefficients, delta, solver info."""
    p, q, sp, sq = _rows(design)
    npar = p.shape[1]
    # Rows divided by their scale before the solver sees them: the same constraints, but every
    # row of order one (unscaled, late samples of a decaying trajectory have entries far below
    # HiGHS's 1e-9 small-coefficient threshold and would be distorted). A sample with phi = 0
    # (x^ = 0) cannot have v > 0: the problem is rejected; one with psi = 0 constrains nothing.
    if np.any(sp == 0.0):
        raise ProblemError(f"{int((sp == 0.0).sum())} samples are at x^ = 0, where v > 0 cannot hold: "
                           "start the trajectories away from the equilibrium")
    p = p / sp[:, None]
    q = q[sq > 0.0] / sq[sq > 0.0][:, None]
    t0 = time.perf_counter()
    if not require_pd:
        a_ub = np.vstack([np.hstack([-p, np.ones((p.shape[0], 1))]), np.hstack([q, np.ones((q.shape[0], 1))])])
        res = scipy.optimize.linprog(np.r_[np.zeros(npar), -1.0], A_ub=a_ub, b_ub=np.zeros(a_ub.shape[0]),
                                     bounds=[(-1.0, 1.0)] * npar + [(None, 1.0)], method="highs")
        if res.status != 0:
            raise RuntimeError(f"linprog (HiGHS) failed: {res.message}")
        a = res.x[:npar]
        solver = {"name": "scipy.optimize.linprog (HiGHS)", "status": res.message,
                  "iterations": int(getattr(res, "nit", -1))}
    else:
        import cvxpy as cp  # only needed for the definite variant

        a_var = cp.Variable(npar)
        delta = cp.Variable()
        b_expr = _form_expr(cp, a_var, design.pairs, design.k)
        cons = [p @ a_var >= delta, q @ a_var <= -delta,
                cp.abs(a_var) <= 1.0, delta <= 1.0, b_expr - delta * np.eye(design.k) >> 0]
        prob = cp.Problem(cp.Maximize(delta), cons)
        prob.solve(solver=cp.CLARABEL)
        if a_var.value is None:
            raise RuntimeError(f"cvxpy/Clarabel failed: {prob.status}")
        a = np.asarray(a_var.value, dtype=float)
        solver = {"name": "cvxpy + Clarabel (SDP)", "status": prob.status}
    wall = time.perf_counter() - t0
    if np.abs(a).max() > 0.0:  # a = 0 (delta = 0): no form has a positive margin
        a = a / np.abs(a).max()
    return {"coefficients": a, "delta": lp_margin(design, a), "solver": solver, "wall_s": wall}


def _form_expr(cp, a_var, pairs, k):
    """B(a) as a symmetric cvxpy expression."""
    terms = []
    for idx, (i, j) in enumerate(pairs):
        e = np.zeros((k, k))
        if i == j:
            e[i, i] = 1.0
        else:
            e[i, j] = e[j, i] = 0.5
        terms.append(a_var[idx] * e)
    return sum(terms)


def synth_statistical(design: Design, bound: float = 1e6, maxiter: int = 300, popsize: int = 20,
                      seed: int = 1, require_pd: bool = False, quiet: bool = False) -> dict:
    """The paper's search (eq. 7) by differential evolution; see the module docstring."""
    npar = design.phi.shape[-1]

    gen = {"n": 0, "best_init": None, "candidates": 0, "population": None}

    k = design.k
    rows_l, cols_l = np.tril_indices(k)
    pi = np.array([i for i, _ in design.pairs])
    pj = np.array([j for _, j in design.pairs])
    mult = np.where(pi == pj, 1.0, 2.0)

    def to_coefficients(x):  # (P, S) search variables -> (P, S) coefficients of eq. (4)
        if not require_pd:
            return x
        low = np.zeros((x.shape[1], k, k))
        low[:, rows_l, cols_l] = x.T  # B = L L^T: every candidate is positive semidefinite
        b = low @ np.transpose(low, (0, 2, 1))
        return (b[:, pi, pj] * mult).T

    def objective(x):  # vectorized=True: x is (P, S), one column per candidate
        cols = x if x.ndim == 2 else x[:, None]
        gen["candidates"] += cols.shape[1]
        if gen["population"] is None:  # the Sobol initial population is rounded up to 2^m
            gen["population"] = cols.shape[1]
        j = np.asarray(j_st(design, to_coefficients(cols)), dtype=float)
        return j if x.ndim == 2 else float(j[0])

    def callback(intermediate_result):
        gen["n"] += 1
        if gen["best_init"] is None:
            gen["best_init"] = float(intermediate_result.fun)
        if not quiet:
            progress("statistical: generations", min(gen["n"], maxiter), maxiter,
                     f"J_st = {intermediate_result.fun:.3f}")
        return bool(intermediate_result.fun <= 0.0)

    # With require_pd the variables are the entries of L (bounds +-sqrt(bound), so that the
    # coefficients stay within +-bound up to the factor k of the product).
    var_bound = float(np.sqrt(bound)) if require_pd else bound
    t0 = time.perf_counter()
    res = scipy.optimize.differential_evolution(
        objective, [(-var_bound, var_bound)] * npar, seed=seed, maxiter=maxiter, popsize=popsize, tol=0.0,
        atol=0.0, polish=False, init="sobol", vectorized=True, updating="deferred", callback=callback)
    wall = time.perf_counter() - t0
    if not quiet and res.fun <= 0.0 and gen["n"] < maxiter:
        progress("statistical: generations", maxiter, maxiter, f"J_st = 0 at generation {gen['n']}")
    coefficients = to_coefficients(np.asarray(res.x, dtype=float)[:, None])[:, 0]
    return {"coefficients": coefficients, "J": float(res.fun),
            "solver": {"name": "scipy.optimize.differential_evolution", "seed": seed,
                       "maxiter": maxiter, "popsize": popsize, "bounds": [-var_bound, var_bound],
                       "variables": "Cholesky factor L of B = L L^T" if require_pd else "coefficients a_p",
                       "init": "sobol", "polish": False, "generations": gen["n"],
                       "evaluations": gen["candidates"], "message": str(res.message),
                       "population": gen["population"],
                       "budget_evaluations": int(gen["population"] * (maxiter + 1)),
                       "best_J_of_initial_population": gen["best_init"]},
            "wall_s": wall}


def evaluate(design: Design, coefficients: np.ndarray) -> dict:
    """J_st, the violation rate and the definiteness of one form on one sample set."""
    a = np.asarray(coefficients, dtype=float)
    h = violations(design, a)
    v = design.phi @ a
    vdot = design.psi @ a
    b = form_matrix(a, design.pairs, design.k)
    eig = np.linalg.eigvalsh(b)
    return {"J_st": float(j_st(design, a)), "violation_rate": float(h.mean()),
            "violations": int(h.sum()), "points": int(h.size),
            "v_not_positive": int((v <= 0.0).sum()), "vdot_positive": int((vdot > 0.0).sum()),
            "form_eigenvalues": eig.tolist(), "positive_definite": bool(eig[0] > 0.0)}
