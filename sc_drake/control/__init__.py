"""sc_drake: control."""
