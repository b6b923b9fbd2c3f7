"""`python -m telefmg.cli COMMAND ...`: how telefmg.subcommand runs a command in its own process."""

import sys

from .main import main

sys.exit(main())
