"""``python -m probsynth ARGS``: the probsynth command line (the same as the binary)."""

import signal
import sys

from probsynth._native import main

# Ctrl-C ends the process as it ends the binary (the CLI runs without checking Python's
# signal flag).
signal.signal(signal.SIGINT, signal.SIG_DFL)
sys.exit(main(sys.argv[1:]))
