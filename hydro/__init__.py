"""Direct simulation of the full granular hydrodynamics, Eqs. (1)-(6): the ground truth the TDGL answers to.

transport (Table 1, Eq. (7), energy balance), hydro1d (layering, y only), hydro2d (Lees-Edwards shear,
sheared-frame pseudo-spectral, exponential RK4), reference2d (its plain RK4 reference), cost (step costs).
"""
