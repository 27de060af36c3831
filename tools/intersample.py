"""Worst case between the sampling instants, against the sampled worst case (exact, scipy).

The onboard bound is guaranteed at the cycle instants t_k. Between them, at t_k + s, the state is
Phi_s Z_k + w_s with Phi_s = e^{As} + (int_0^s e^{As'} ds') B K (the command of t_k held) and w_s
the disturbance's effect over s, so the exact worst case along l is
    h(l, s) = h_inf(Phi_s^T l) + q int_0^s |B^T e^{A^T s'} l| ds',
h_inf the sampled limit set's support function (gsscommon.model.exact_support). This measures
max_s h(l, s) / h(l, 0) - 1 on a grid of offsets: how much the motion between two cycles can
exceed what the cycles see.

    python -m tools.intersample [--period-s 60 --alpha 1 ...] [--offsets 24]
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import scipy.integrate
import scipy.linalg

from gsscommon.model import OUTPUT_NAMES, exact_support, gain_eq22, output_directions, sampled_loop

ROOT = Path(__file__).resolve().parents[1]


def excess(lambda_deg=45.0, s=(5e-4, 2e-4, 1.5e-4), tau_s=2500.0, alpha=1.0, period_s=60.0, q=2e-8,
           offsets=24) -> np.ndarray:
    """max over s in (0, T) of h(l, s) / h(l, 0) - 1 for the nine outputs (linearized geography)."""
    a, phi = sampled_loop(lambda_deg, s, tau_s, alpha, period_s)
    k = gain_eq22(lambda_deg, s, tau_s, alpha)
    ls = output_directions(lambda_deg)
    base = exact_support(a, phi, period_s, q, ls)
    worst = np.full(len(ls), -np.inf)
    for off in np.linspace(0.0, period_s, offsets + 1)[1:-1]:
        aug = np.zeros((9, 9))
        aug[:6, :6] = a
        aug[3:6, 6:] = np.eye(3)
        e = scipy.linalg.expm(aug * off)
        phi_s = e[:6, :6] + e[:6, 6:] @ k
        inner, _ = scipy.integrate.quad_vec(
            lambda t: np.linalg.norm(scipy.linalg.expm(a * t)[:, 3:].T @ ls.T, axis=0), 0.0, off,
            epsrel=1e-12, epsabs=0.0)
        h = exact_support(a, phi, period_s, q, ls @ phi_s) + q * inner
        worst = np.maximum(worst, h / base - 1.0)
    return worst


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools.intersample", description=__doc__.split("\n\n")[0])
    ap.add_argument("--lambda-deg", type=float, default=45.0)
    ap.add_argument("--s-scale", type=float, default=1.0, help="the paper's s scaled by this")
    ap.add_argument("--tau-s", type=float, default=2500.0)
    ap.add_argument("--alpha", type=float, default=1.0)
    ap.add_argument("--period-s", type=float, default=60.0)
    ap.add_argument("--offsets", type=int, default=24, help="offsets per period evaluated (default 24)")
    args = ap.parse_args(argv)
    if not args.period_s > 0 or args.offsets < 2:
        ap.error("--period-s must be > 0 and --offsets >= 2")
    s = tuple(x * args.s_scale for x in (5e-4, 2e-4, 1.5e-4))
    ex = excess(args.lambda_deg, s, args.tau_s, args.alpha, args.period_s, offsets=args.offsets)
    for name, x in zip(OUTPUT_NAMES, ex, strict=True):
        print(f"{name:10s} between-sample worst case / sampled worst case - 1 = {x: .3e}")
    return 0


if __name__ == "__main__":
    from gsscommon.cli import guarded

    sys.exit(guarded("python -m tools.intersample", main))
