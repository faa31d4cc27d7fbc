"""`python -m dapf`: the dapf command."""

import sys

from .cli import main

sys.exit(main())
