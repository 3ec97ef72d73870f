"""sc_drake: study."""
