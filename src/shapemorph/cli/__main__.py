"""``python -m shapemorph.cli``: the command line."""

import sys

from shapemorph.cli import main

sys.exit(main())
