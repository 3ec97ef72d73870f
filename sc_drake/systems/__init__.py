"""sc_drake: systems."""
