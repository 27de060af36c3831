import sys

from gsscommon.cli import guarded
from tools.lyapunov_synth.cli import main

sys.exit(guarded("python -m tools.lyapunov_synth", main))
