"""Wiring: scenarios, the Drake diagram builder, the closed loop, trials and the teleoperation
session. The only layer that assembles systems into diagrams."""
