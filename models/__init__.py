"""Models shipped with sc_drake (installed as the sc_drake.models data package)."""
