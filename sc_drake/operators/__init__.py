"""sc_drake: operators."""
