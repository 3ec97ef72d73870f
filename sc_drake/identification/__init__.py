"""sc_drake: identification."""
