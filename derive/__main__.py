"""`python -m shearband.derive`: regenerate generated/ (see pipeline.py)."""

from .pipeline import main

main()
