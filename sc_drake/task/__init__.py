"""The task: cycle scoring from logs (the monitor) and run metrics. Pure Python; no pydrake."""
