"""Direct simulation of the full granular hydrodynamics, Eqs. (1)-(6): the ground truth the TDGL answers to."""
