"""``python -m smc_mm ...``: the same as the ``smc-mm`` command."""

import sys

from smc_mm_entry import main

if __name__ == "__main__":
    sys.exit(main())
