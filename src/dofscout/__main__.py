"""``python -m dofscout`` runs the CLI."""

import sys

from dofscout.cli import main

sys.exit(main())
