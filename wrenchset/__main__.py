"""``python -m wrenchset``: the command line, :func:`wrenchset.cli.main`."""

import sys

from .cli import main

sys.exit(main())
