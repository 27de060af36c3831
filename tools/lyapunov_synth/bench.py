"""Wall time of both synthesis methods on Condor-E, same samples, same process (make bench).

Prints one JSON object: seconds for sampling, for each method's solver, and the ratio.
"""
from __future__ import annotations

import json
import sys
import time

from tools.lyapunov_synth import condor
from tools.lyapunov_synth.problem import design_matrices, j_st, sample
from tools.lyapunov_synth.synth import synth_lp, synth_statistical


def measure() -> dict:
    """Sampling and solver wall times of both methods on the same samples."""
    prob = condor.problem()
    t0 = time.perf_counter()
    design = design_matrices(prob, sample(prob, seed=1, quiet=True))
    t_sample = time.perf_counter() - t0
    lp = synth_lp(design)
    st = synth_statistical(design, quiet=True)
    return {
        "trajectories": prob.trajectories, "N": int(design.phi.shape[1]), "sampling_s": t_sample,
        "lp_s": lp["wall_s"], "lp_J_st": float(j_st(design, lp["coefficients"])),
        "statistical_s": st["wall_s"], "statistical_J_st": st["J"],
        "statistical_evaluations": st["solver"]["evaluations"],
        "ratio_statistical_over_lp": st["wall_s"] / lp["wall_s"]}


def main() -> None:
    print(json.dumps(measure()))


if __name__ == "__main__":
    from gsscommon.cli import guarded

    sys.exit(guarded("python -m tools.lyapunov_synth.bench", main))
