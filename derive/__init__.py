"""Symbolic derivation (SymPy): the continuum theory and the code its generators print."""
