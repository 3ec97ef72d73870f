"""Teleoperation input, pure part: gamepad/keyboard mapping to the ISO lever pattern, the link
rules (staleness, dead-man) and the names of the Meshcat controls that the operator input and
the teleop page share. Pure Python; no pydrake."""
