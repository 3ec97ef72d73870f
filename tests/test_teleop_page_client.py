"""The scripted teleop page (teleop.page_client) and the hand-written subgoal model."""

import numpy as np
import pytest

from sc_drake.identification.model import HAND_CYCLE, cyclic_model
from sc_drake.teleop.devices import HEARTBEAT
from sc_drake.teleop.page_client import gamepad_message, heartbeat_message, sweep


def test_messages_have_the_pages_shape():
    msg = gamepad_message([0.1, -0.2, 0.3, -0.4])
    assert msg["type"] == "gamepad" and msg["gamepad"]["axes"] == [0.1, -0.2, 0.3, -0.4]
    assert msg["gamepad"]["button_values"] == [0.0] * 17
    assert heartbeat_message(1234) == {"type": "slider", "name": HEARTBEAT, "value": 234}
    assert max(abs(a) for t in np.linspace(0, 20, 200) for a in sweep(t)) <= 0.6


def test_cyclic_model_by_hand():
    m = cyclic_model(HAND_CYCLE, std=0.03, leave=0.02)
    k = len(HAND_CYCLE)
    assert np.allclose(m.transition.sum(axis=1), 1.0)
    assert m.transition[0, 1] == pytest.approx(1 - 0.02 * (k - 1))
    assert m.transition[k - 1, 0] == pytest.approx(1 - 0.02 * (k - 1))
    assert np.allclose(m.covariances[0], np.eye(4) * 0.03**2)
    for bad in ({"poses": HAND_CYCLE[:1]}, {"std": 0.0}, {"leave": 0.2}):
        with pytest.raises(ValueError):
            cyclic_model(**bad)
