"""``python -m trajscale``: the ``trajscale`` command (``trajscale.cli``), for when the script is not on PATH."""

import sys

from trajscale.cli import main

if __name__ == "__main__":
    sys.exit(main())
