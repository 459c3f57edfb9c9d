"""Build of the compiled kernels in generated/ (the rest of the metadata is in pyproject.toml)."""

from setuptools import setup

setup()
