"""`python -m ndo` is the `ndo` command."""

import sys

from ndo.cli import main

sys.exit(main())
