"""``python -m sc_drake``: the ``sc-drake`` command line."""

import sys

from sc_drake.cli import main

sys.exit(main())
