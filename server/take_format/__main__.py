"""``python -m server.take_format``: the vectors and check commands (see vectors.main)."""

import sys

from .vectors import main

sys.exit(main())
