"""``python -m gnet.cli ...`` runs the ``gnet`` command."""

import sys

try:  # a Ctrl-C in the first milliseconds gets the command's line too, not a traceback
    from gnet.cli import main
except KeyboardInterrupt:
    print("gnet: interrupted; rerun the same command to resume", file=sys.stderr)
    sys.exit(130)

sys.exit(main())
