"""`python -m hdbench.cli`."""

import sys

from hdbench.cli import main

if __name__ == "__main__":
    sys.exit(main())
