"""sc_drake: soil."""
