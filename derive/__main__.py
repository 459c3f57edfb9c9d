"""`python -m shearband.derive [generate | report]`: regenerate generated/ (see pipeline.py)."""

import sys

from .pipeline import main

main(stages=sys.argv[1] if len(sys.argv) > 1 else "all")
