"""Render the closed loop's block diagram (Drake's Graphviz picture) into this folder.

    python docs/make_loop_diagram.py        # writes docs/img/closed_loop_bsc_sa.png (needs `dot`)

The picture is Drake's ``GetGraphvizString(max_depth=1)`` of the ``bsc_sa`` closed loop with
a simulated operator: the two named sub-diagrams, ``excavator_station`` and
``shared_controller``, are drawn as one block each, with their exported ports.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))  # this checkout's sc_drake

from sc_drake.control.subgoals import SubgoalSet  # noqa: E402
from sc_drake.operators.params import novice  # noqa: E402
from sc_drake.sim.closed_loop import build_closed_loop  # noqa: E402
from sc_drake.sim.scenario import Scenario  # noqa: E402
from sc_drake.systems.operator_system import OperatorModel  # noqa: E402


def main() -> None:
    scenario = Scenario(mode="bsc_sa")
    q = np.array([0.0, 0.5, 1.0, 0.5])
    subgoals = SubgoalSet(np.stack([q, q + [0.0, 0.2, 0.0, 0.0]]), np.full((2, 2), 0.5))
    operator = OperatorModel(novice(0), seed=0, period=scenario.control_period)
    loop = build_closed_loop(scenario, operator, subgoals)
    dot = loop.diagram.GetGraphvizString(max_depth=1)
    out = HERE / "img" / "closed_loop_bsc_sa.png"
    png = subprocess.run(["dot", "-Tpng"], input=dot.encode(), capture_output=True, check=True)
    out.write_bytes(png.stdout)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
