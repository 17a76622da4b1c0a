"""``python -m gnet ...`` runs the ``gnet`` command."""

import sys

from gnet.cli import main

sys.exit(main())
