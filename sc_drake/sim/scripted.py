"""Scripted open-loop command sequences (pure python): a timed list of valve commands.

Used by ``sc-drake demo``'s open-loop part and by tests: each segment holds a command for a
duration. :func:`dig_and_dump_script` is one trenching + truck-loading cycle by hand-made
lever moves, about 20 s long.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class CommandScript:
    """Piecewise-constant valve commands.

    Attributes:
        durations: segment durations, s, shape (S,), all > 0.
        commands: commands per segment, shape (S, 4), in [-1, 1].
    """

    durations: tuple[float, ...]
    commands: tuple[tuple[float, float, float, float], ...]

    def __post_init__(self) -> None:
        if len(self.durations) != len(self.commands) or not self.durations:
            raise ValueError("CommandScript needs one command per duration, at least one")
        if any(not d > 0 for d in self.durations):
            raise ValueError("CommandScript.durations must be > 0")
        c = np.asarray(self.commands, dtype=float)
        if c.shape[1] != 4 or np.any(np.abs(c) > 1) or not np.all(np.isfinite(c)):
            raise ValueError("CommandScript.commands must be finite 4-vectors in [-1, 1]")

    @property
    def total_time(self) -> float:
        return float(sum(self.durations))

    def breaks(self) -> np.ndarray:
        """Segment start times, s, shape (S + 1,) (the last entry is the end)."""
        return np.concatenate([[0.0], np.cumsum(self.durations)])

    def command_at(self, t: float) -> np.ndarray:
        """The command at time t (the last command after the end), shape (4,)."""
        k = int(np.searchsorted(self.breaks(), t, side="right")) - 1
        return np.asarray(self.commands[min(max(k, 0), len(self.commands) - 1)], dtype=float)


def dig_and_dump_script(repeat: int = 1) -> CommandScript:
    """One (or ``repeat``) hand-made trenching and truck-loading cycles, ≈ 21 s each.

    From the carry pose: lower the boom and open the bucket over the trench, push in, pull
    the stick in while curling, lift, swing left to the truck, dump, swing back.
    """
    seg = [
        (2.0, (0.0, -0.8, -0.6, -0.7)),  # boom down, stick out, open bucket
        (1.5, (0.0, -0.6, 0.0, 0.0)),  # insert
        (2.5, (0.0, 0.0, 0.8, 0.6)),  # drag the stick in while curling
        (1.5, (0.0, 0.0, 0.0, 0.9)),  # curl closed
        (2.5, (0.0, 1.0, 0.0, 0.0)),  # lift
        (2.5, (0.8, 0.4, -0.3, 0.0)),  # swing left to the truck, raising
        (1.5, (0.0, 0.0, 0.0, -1.0)),  # dump
        (2.5, (-0.8, 0.0, 0.3, 0.0)),  # swing back
        (2.0, (0.0, -0.3, 0.2, 0.8)),  # back to carry
        (1.0, (0.0, 0.0, 0.0, 0.0)),  # hold
    ]
    seg = seg * repeat
    return CommandScript(tuple(d for d, _ in seg), tuple(c for _, c in seg))
