"""Problem definition and sampling for the statistical synthesis of Lyapunov functions (seed 002).

A problem is an ODE dx/dt = f(t, x, omega) in physical units, the uncontrolled factors omega
(uniform on a box, as in the paper), the map omega -> x(0), the nondimensionalization constants
x_bar (x^ = x / x_bar, eq. 9's coordinates), the time grid and the number L of trajectories.
The basis is the full quadratic form of eq. (4): one coefficient per monomial x^_i x^_j, i <= j.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.integrate

from gsscommon.progress import progress

INTEGRATORS = ("dop853", "sequential-euler")


class ProblemError(ValueError):
    """A problem definition that cannot be sampled; the message names the bad field."""


@dataclass(frozen=True)
class Factor:
    """One uncontrolled factor: uniform on [low, high] (the paper's distribution)."""
    name: str
    low: float
    high: float
    unit: str = ""


@dataclass
class Problem:
    name: str
    state_names: Sequence[str]
    state_units: Sequence[str]
    rhs: Callable[[float, np.ndarray, np.ndarray], np.ndarray]
    initial_state: Callable[[np.ndarray], np.ndarray]
    factors: Sequence[Factor]
    x_bar: Sequence[float]
    duration_s: float
    dt_s: float
    trajectories: int
    # Monomials (i, j), i <= j, in the order of the coefficients; None: squares, then i < j
    # in lexicographic order.
    pairs: Sequence[tuple[int, int]] | None = None
    rtol: float = 1e-10
    # "dop853": scipy's adaptive 8th-order Runge-Kutta (default); "sequential-euler": one Euler
    # step of dt per sample, each component updated with the latest values of the others (the
    # scheme that reproduces seed 002's Table 3, see tools/lyapunov_synth/condor.py).
    integrator: str = "dop853"
    extra: dict = field(default_factory=dict)  # problem constants, reported in the JSON

    @property
    def k(self) -> int:
        return len(self.state_names)

    def monomials(self) -> list[tuple[int, int]]:
        if self.pairs is not None:
            return [tuple(p) for p in self.pairs]
        k = self.k
        return [(i, i) for i in range(k)] + [(i, j) for i in range(k) for j in range(i + 1, k)]

    def times(self) -> np.ndarray:
        """t_n = (n - 1) dt from the initial state, n = 1..N, N = ceil(duration / dt): 1300 s at
        14 s gives N = 93, as in Table 3 (whose first row is the initial state, labelled 14 s)."""
        n = int(math.ceil(self.duration_s / self.dt_s - 1e-9))
        return self.dt_s * np.arange(n)

    def _finite(self, name: str, value) -> None:
        arr = np.asarray(value, dtype=float)
        if not np.all(np.isfinite(arr)):
            raise ProblemError(f"{self.name}: {name} must be finite, got {value!r}")

    def _check_state(self) -> None:
        k = self.k
        if k < 1:
            raise ProblemError(f"{self.name}: state_names must not be empty")
        if len(self.state_units) != k:
            raise ProblemError(f"{self.name}: state_units has {len(self.state_units)} entries, "
                               f"state_names {k}")
        self._finite("x_bar", self.x_bar)
        if len(self.x_bar) != k:
            raise ProblemError(f"{self.name}: x_bar has {len(self.x_bar)} entries, expected {k}")
        for i, xb in enumerate(self.x_bar):
            if not xb > 0.0:
                raise ProblemError(f"{self.name}: x_bar[{i}] ({self.state_names[i]}) must be > 0, "
                                   f"got {xb!r}")

    def _check_sampling(self) -> None:
        self._finite("duration_s", self.duration_s)
        self._finite("dt_s", self.dt_s)
        if not self.dt_s > 0.0:
            raise ProblemError(f"{self.name}: dt_s must be > 0, got {self.dt_s!r}")
        if not self.duration_s >= self.dt_s:
            raise ProblemError(f"{self.name}: duration_s ({self.duration_s!r}) must be >= dt_s "
                               f"({self.dt_s!r})")
        if self.times().size > 100000:
            raise ProblemError(f"{self.name}: duration_s / dt_s gives {self.times().size} "
                               "time points; at most 100000")
        if not isinstance(self.trajectories, (int, np.integer)) or self.trajectories < 1:
            raise ProblemError(f"{self.name}: trajectories must be an integer >= 1, got "
                               f"{self.trajectories!r}")

    def _check_factors(self) -> None:
        if len(self.factors) < 1:
            raise ProblemError(f"{self.name}: factors must not be empty")
        for i, fac in enumerate(self.factors):
            self._finite(f"factors[{i}] ({fac.name}) low", fac.low)
            self._finite(f"factors[{i}] ({fac.name}) high", fac.high)
            if not fac.high > fac.low:
                raise ProblemError(f"{self.name}: factors[{i}] ({fac.name}) has an empty range: "
                                   f"low {fac.low!r} >= high {fac.high!r}")

    def _check_model(self) -> None:
        k = self.k
        if self.integrator not in INTEGRATORS:
            raise ProblemError(f"{self.name}: integrator must be one of {', '.join(INTEGRATORS)}, "
                               f"got {self.integrator!r}")
        if not (0.0 < self.rtol < 1e-3):
            raise ProblemError(f"{self.name}: rtol must be in (0, 1e-3), got {self.rtol!r}")
        for p, (i, j) in enumerate(self.monomials()):
            if not (0 <= i <= j < k):
                raise ProblemError(f"{self.name}: pairs[{p}] = {(i, j)} is not i <= j < {k}")
        if len(set(self.monomials())) != len(self.monomials()):
            raise ProblemError(f"{self.name}: pairs has duplicates")
        mid = np.array([0.5 * (f.low + f.high) for f in self.factors])
        x0 = np.asarray(self.initial_state(mid), dtype=float)
        if x0.shape != (k,):
            raise ProblemError(f"{self.name}: initial_state returns shape {x0.shape}, expected ({k},)")
        self._finite("initial_state(mid-range factors)", x0)
        f0 = np.asarray(self.rhs(0.0, x0, mid))
        if f0.shape != (k,):
            raise ProblemError(f"{self.name}: rhs returns shape {f0.shape}, expected ({k},)")
        self._finite("rhs(mid-range initial state)", f0)

    def validate(self) -> None:
        """Every field checked; ProblemError names the first one wrong."""
        self._check_state()
        self._check_sampling()
        self._check_factors()
        self._check_model()


@dataclass
class Samples:
    """Sampled trajectories: omega (L, m); t (N,); x and dxdt (L, N, k), physical units."""
    omega: np.ndarray
    t: np.ndarray
    x: np.ndarray
    dxdt: np.ndarray


def sample(problem: Problem, seed: int, trajectories: int | None = None,
           label: str | None = None, quiet: bool = False) -> Samples:
    """Draw omega uniformly, integrate each trajectory (scipy DOP853) and record x and f(x)."""
    problem.validate()
    count = problem.trajectories if trajectories is None else trajectories
    if count < 1:
        raise ProblemError(f"{problem.name}: trajectories must be >= 1, got {count}")
    rng = np.random.default_rng(seed)
    lo = np.array([f.low for f in problem.factors])
    hi = np.array([f.high for f in problem.factors])
    t = problem.times()
    omega = lo + (hi - lo) * rng.random((count, lo.size))
    xs = np.empty((count, t.size, problem.k))
    fs = np.empty_like(xs)
    for ell in range(count):
        x0 = np.asarray(problem.initial_state(omega[ell]), dtype=float)
        xs[ell], fs[ell] = trajectory(problem, x0, omega[ell], t, label=f"trajectory {ell}")
        if not quiet:
            progress(label or f"{problem.name}: trajectories", ell + 1, count)
    if not (np.all(np.isfinite(xs)) and np.all(np.isfinite(fs))):
        raise ProblemError(f"{problem.name}: non-finite state or derivative along a trajectory")
    return Samples(omega=omega, t=t, x=xs, dxdt=fs)


def trajectory(problem: Problem, x0: np.ndarray, omega: np.ndarray, t: np.ndarray,
               label: str = "trajectory") -> tuple[np.ndarray, np.ndarray]:
    """x(t_n) from x0 with the problem's integrator, and f at each sample: (N, k) each."""
    if problem.integrator == "sequential-euler":
        x = sequential_euler(problem, x0, omega, t)
    else:
        sol = scipy.integrate.solve_ivp(lambda tt, xx: problem.rhs(tt, xx, omega), (0.0, t[-1]), x0,
                                        method="DOP853", t_eval=t, rtol=problem.rtol,
                                        atol=problem.rtol * 1e-2 * np.asarray(problem.x_bar, dtype=float))
        if not sol.success or sol.y.shape[1] != t.size:
            raise ProblemError(f"{problem.name}: {label} (omega = {np.asarray(omega).tolist()}) failed to "
                               f"integrate: {sol.message}")
        x = sol.y.T
    return x, np.array([problem.rhs(tn, xn, omega) for tn, xn in zip(t, x, strict=True)])


def sequential_euler(problem: Problem, x0: np.ndarray, omega: np.ndarray, t: np.ndarray) -> np.ndarray:
    """x_i <- x_i + dt f_i(x) for i = 1..k in turn, x holding the components already updated."""
    out = np.empty((t.size, x0.size))
    x = np.array(x0, dtype=float)
    out[0] = x
    for n in range(1, t.size):
        dt = t[n] - t[n - 1]
        for i in range(x.size):
            x[i] += dt * problem.rhs(t[n - 1], x, omega)[i]
        out[n] = x
    return out


@dataclass
class Design:
    """The linear data of the synthesis: v_n = phi_n . a, dv/dt_n = psi_n . a (per second)."""
    phi: np.ndarray  # (L, N, P)
    psi: np.ndarray  # (L, N, P)
    pairs: list[tuple[int, int]]
    k: int


def design_matrices(problem: Problem, samples: Samples) -> Design:
    """Monomials x^_i x^_j and their time derivatives along f, in x^ = x / x_bar."""
    x_bar = np.asarray(problem.x_bar, dtype=float)
    xh = samples.x / x_bar
    fh = samples.dxdt / x_bar
    pairs = problem.monomials()
    phi = np.stack([xh[..., i] * xh[..., j] for i, j in pairs], axis=-1)
    psi = np.stack([fh[..., i] * xh[..., j] + xh[..., i] * fh[..., j] for i, j in pairs], axis=-1)
    return Design(phi=phi, psi=psi, pairs=pairs, k=problem.k)


def form_matrix(coefficients: np.ndarray, pairs: Sequence[tuple[int, int]], k: int) -> np.ndarray:
    """Symmetric B with v = x^T B x: b_ii = a_p for squares, b_ij = b_ji = a_p / 2 otherwise."""
    b = np.zeros((k, k))
    for a, (i, j) in zip(coefficients, pairs, strict=True):
        if i == j:
            b[i, i] = a
        else:
            b[i, j] = b[j, i] = 0.5 * a
    return b


def coefficients_of(b: np.ndarray, pairs: Sequence[tuple[int, int]]) -> np.ndarray:
    """Inverse of form_matrix for a symmetric b."""
    return np.array([b[i, i] if i == j else b[i, j] + b[j, i] for i, j in pairs])


def violations(design: Design, coefficients: np.ndarray) -> np.ndarray:
    """h_n of eq. (5) per trajectory and time, (L, N) booleans; coefficients (P,) or (P, S)."""
    v = design.phi @ coefficients
    vdot = design.psi @ coefficients
    return ~((v > 0.0) & (vdot <= 0.0))


def j_st(design: Design, coefficients: np.ndarray):
    """J_st of eq. (6): sum over the N times of M[h_n], the mean over the L trajectories."""
    h = violations(design, coefficients)
    return h.mean(axis=0).sum(axis=0)
