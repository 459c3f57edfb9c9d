"""Direct simulation of the full granular hydrodynamics, Eqs. (1)-(6): the ground truth the TDGL answers to.

transport (Table 1, Eq. (7), energy balance), hydro1d (layering, y only), hydro2d (Lees-Edwards shear,
sheared-frame pseudo-spectral, exponential RK4 with cached phases), reference2d (its plain RK4 reference), cost
(step costs), band (the saturated 1D band by Newton), scene / runner / figures (`shearband hydro2d SCENE`: scene
files, run directories, figures).
"""
