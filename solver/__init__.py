"""Numeric runtime of shearband: scenes, steppers, outputs, figures, command line. No SymPy."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("shearband")
except PackageNotFoundError:  # running from a source tree without an install
    __version__ = "0+unknown"
