"""Statistical synthesis of quadratic Lyapunov functions from simulated trajectories (seed 002).

problem.py: problem definition, sampling, J_st; synth.py: the statistical and LP methods;
condor.py: the paper's Condor-E example; geo.py: the GEO station-keeping loop; cli.py: the
command line (python -m tools.lyapunov_synth --help).
"""
