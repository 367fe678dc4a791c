"""``python -m server``: the ``spikeball`` command line."""

import sys

from server.cli import main

sys.exit(main())
