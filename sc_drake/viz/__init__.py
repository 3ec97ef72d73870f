"""sc_drake: viz."""
