"""``python -m top_app`` is the same as ``top``."""

import sys

from top_app.cli import main

sys.exit(main())
