import sys

from tools.lyapunov_synth.cli import main

sys.exit(main())
