"""``python -m probsynth ARGS``: the probsynth command line (the same as the binary)."""

import sys

from probsynth._native import main

sys.exit(main(sys.argv[1:]))
