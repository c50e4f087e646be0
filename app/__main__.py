"""`python -m app ...`: the stand's command line."""

import sys

from app.cli import main

sys.exit(main())
