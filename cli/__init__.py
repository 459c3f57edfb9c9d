"""The `shearband` command line."""
