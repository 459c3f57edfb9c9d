"""What the derivation writes and the solver reads: coefficient tables and kernels (`make derive`)."""
