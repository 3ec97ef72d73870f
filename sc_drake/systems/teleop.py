"""A person's device as the operator: Meshcat gamepad (ISO pattern) or keyboard sliders.

:class:`MeshcatOperatorInput` takes the place of the simulated ``OperatorModel``: it has the
same ``operator_command`` output (4), sampled at the control period into discrete state (so
logs and replays are deterministic and no algebraic loop forms).

Precedence: a connected gamepad (``GetGamepad().index`` not None) drives the machine; without
one the keyboard sliders do (see :data:`sc_drake.devices.KEYBOARD_KEYS`; Space or the "Stop"
button zeroes them). If a gamepad that was connected disappears, the command drops to zero
(the machine holds) rather than repeating the last command.
"""

from __future__ import annotations

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.systems.framework import LeafSystem

from sc_drake.conventions import JOINT_NAMES, NUM_JOINTS
from sc_drake.devices import GAMEPAD_DEAD_ZONE, KEYBOARD_KEYS, iso_command

STOP_BUTTON = "Stop (Space)"


class MeshcatOperatorInput(LeafSystem):
    """Reads the person's device every ``period`` s; output ``operator_command`` (4)."""

    def __init__(
        self,
        meshcat: Meshcat,
        period: float = 0.01,
        dead_zone: float = GAMEPAD_DEAD_ZONE,
        keyboard: bool = True,
    ) -> None:
        super().__init__()
        self._meshcat = meshcat
        self._dead_zone = dead_zone
        self._keyboard = keyboard
        # state: command (4), source (0 none, 1 gamepad, 2 keyboard), gamepad seen (0/1)
        self._state = self.DeclareDiscreteState(NUM_JOINTS + 2)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareVectorOutputPort(
            "operator_command",
            NUM_JOINTS,
            self._calc_command,
            prerequisites_of_calc={self.xd_ticket()},
        )
        self.DeclareVectorOutputPort(
            "input_source", 1, self._calc_source, prerequisites_of_calc={self.xd_ticket()}
        )
        self._stop_clicks = 0
        if keyboard:
            for name in JOINT_NAMES:
                dec, inc = KEYBOARD_KEYS[name]
                meshcat.AddSlider(name, -1.0, 1.0, 0.25, 0.0, dec, inc)
            meshcat.AddButton(STOP_BUTTON, "Space")

    def _calc_command(self, context, output) -> None:
        output.SetFromVector(context.get_discrete_state(self._state).get_value()[:NUM_JOINTS])

    def _calc_source(self, context, output) -> None:
        output.SetAtIndex(0, context.get_discrete_state(self._state).get_value()[NUM_JOINTS])

    def read_device(self, gamepad_seen: bool) -> tuple[np.ndarray, int, bool]:
        """(command, source, gamepad_seen) from the device now."""
        pad = self._meshcat.GetGamepad()
        if pad.index is not None and len(pad.axes) >= 4:
            return iso_command(pad.axes, self._dead_zone), 1, True
        if gamepad_seen:
            return np.zeros(NUM_JOINTS), 0, True  # gamepad lost: hold the machine
        if not self._keyboard:
            return np.zeros(NUM_JOINTS), 0, False
        clicks = self._meshcat.GetButtonClicks(STOP_BUTTON)
        if clicks != self._stop_clicks:
            self._stop_clicks = clicks
            for name in JOINT_NAMES:
                self._meshcat.SetSliderValue(name, 0.0)
        u = np.array([self._meshcat.GetSliderValue(n) for n in JOINT_NAMES])
        return np.clip(u, -1.0, 1.0), 2, False

    def _update(self, context, discrete_state) -> None:
        x = context.get_discrete_state(self._state).get_value()
        u, source, seen = self.read_device(bool(x[NUM_JOINTS + 1]))
        discrete_state.get_mutable_vector(self._state).SetFromVector(
            np.concatenate([u, [source, float(seen)]])
        )
