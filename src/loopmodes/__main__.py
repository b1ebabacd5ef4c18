"""``python -m loopmodes``: the command-line interface."""

import sys

from loopmodes.cli import main

sys.exit(main())
