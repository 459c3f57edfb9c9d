"""`make bench`: speed against accuracy of the solvers, measured side by side in one process."""
