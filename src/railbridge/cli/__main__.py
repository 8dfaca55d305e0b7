"""``python -m railbridge.cli``: the same program as the ``railbridge`` console script."""

import sys

from .main import main

sys.exit(main())
