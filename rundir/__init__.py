"""Run directories shared by every long command: safe locations, locks, atomic files, provenance."""
