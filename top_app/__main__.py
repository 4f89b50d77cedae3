"""``python -m top_app`` is the same as ``top``."""

import sys

from top_app.entry import main

sys.exit(main())
