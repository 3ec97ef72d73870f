"""Teleoperation input, pure part: gamepad/keyboard mapping to the ISO lever pattern and the
link rules (staleness, dead-man). Pure Python; no pydrake."""
