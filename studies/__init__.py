"""Committed comparisons of the theory with the direct simulations, and the sweeps that run them."""
