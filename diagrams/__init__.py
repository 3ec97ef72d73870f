"""YAML scenarios shipped with sc_drake (installed as the sc_drake.diagrams data package)."""
