"""``python -m pregrasp``: the command line (the same as the ``pregrasp`` script)."""

import sys

try:
    from .cli import run
except KeyboardInterrupt:  # interrupted while starting up: one line, as everywhere else
    print("pregrasp: interrupted; nothing was written", file=sys.stderr)
    sys.exit(130)

run()
