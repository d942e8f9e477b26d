"""``python -m acc_sumo`` runs the CLI."""

import sys

from acc_sumo.cli import main

sys.exit(main())
