"""``python -m hctctrl``: the same as the ``hctctrl`` command."""

import sys

from hctctrl.cli import main

sys.exit(main())
