"""Entry point of ``python -m landlab_granularflow.ensemble``."""

import sys

from .command import main_ensemble

if __name__ == "__main__":
    sys.exit(main_ensemble())
