"""The shared controller: intent prediction, DSC blending and subgoal adjustment as one named
sub-diagram, for one mode.

:class:`SharedController` takes the operator's command and the machine's state and gives the
command for the valves. Inside, by the scenario's mode:

- ``manual``: a pass-through, u_b = u_h (no prediction, no assistance);
- ``bsc``: :class:`~sc_drake.systems.shared_control.IntentPredictor` →
  :class:`~sc_drake.systems.shared_control.DscBlender` toward the nominal subgoals;
- ``bsc_sa``: ``bsc`` plus the :class:`~sc_drake.systems.shared_control.SubgoalAdjuster`
  (Algorithm 2), whose subgoal set feeds the predictor and whose ``hold`` (the S flag) feeds
  predictor and blender (Remark 3). The adjuster encodes the operator's command u_h, never the
  blended one (Remark 2).

With ``shared_control.intent_source: oracle`` (a diagnostic) the predictor is an
:class:`~sc_drake.systems.shared_control.OracleIntentPredictor`, and the controller has one
more input, ``intended_goal`` [4] rad: the simulated operator's own goal.

Exported ports (sizes in brackets):

- in ``operator_command`` [4], u_h in [-1, 1]; in ``state`` [8], ``[q rad, v rad/s]``
  (``bsc`` and ``bsc_sa``; a manual controller reads no state);
- out ``blended_command`` [4], u_b in [-1, 1];
- diagnostics (``bsc``, ``bsc_sa``): ``target`` [4] rad, ``target_index`` [1],
  ``confidence`` [1], ``last_visited`` [1] from the predictor; ``assist_command`` [4],
  ``blend_weight`` [1] (p*), ``oem`` [1] (ω) from the blender;
- ``bsc_sa`` also: ``hold`` [1], ``aehr`` [8] (box lo, hi, rad) and ``subgoals`` (abstract
  :class:`~sc_drake.control.subgoals.SubgoalSet`, the adjusted set) from the adjuster.
"""

from __future__ import annotations

import dataclasses

from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import PassThrough

from sc_drake.control.subgoals import SubgoalSet
from sc_drake.machine.conventions import NUM_JOINTS
from sc_drake.sim.scenario import Scenario
from sc_drake.systems.shared_control import (
    DscBlender,
    IntentPredictor,
    OracleIntentPredictor,
    SubgoalAdjuster,
)

#: Diagnostic outputs per assisted mode (after ``blended_command``), in order.
PREDICTOR_OUTPUTS = ("target", "target_index", "confidence", "last_visited")
BLENDER_OUTPUTS = ("assist_command", "blend_weight", "oem")
ADJUSTER_OUTPUTS = ("hold", "aehr", "subgoals")


class SharedController(Diagram):
    """The shared controller of ``scenario.mode`` (see the module docstring for its ports).

    Args:
        scenario: the run's scenario (its ``mode``, ``control_period`` and ``shared_control``).
        subgoals: the nominal subgoal set, (K, 4) rad, or anything
            :meth:`~sc_drake.control.subgoals.SubgoalSet.from_any` reads (required in ``bsc``
            and ``bsc_sa``; ignored in ``manual``).

    Attributes:
        scenario: the scenario it was built from.
        subgoals: the nominal :class:`SubgoalSet` (None in ``manual``).
        predictor, blender: the intent predictor and the DSC blender (None in ``manual``).
        adjuster: the subgoal adjuster (``bsc_sa`` only, else None).

    Raises:
        ValueError: an assisted mode without subgoals.
    """

    def __init__(self, scenario: Scenario, subgoals=None) -> None:
        super().__init__()
        mode = scenario.mode
        if mode != "manual" and subgoals is None:
            raise ValueError(f"mode {mode!r} needs a subgoal set (got None)")
        self.scenario = scenario
        self.subgoals = None if mode == "manual" else SubgoalSet.from_any(subgoals)
        self.predictor = self.blender = self.adjuster = None
        builder = DiagramBuilder()
        if mode == "manual":
            through = builder.AddNamedSystem("manual_pass_through", PassThrough(NUM_JOINTS))
            builder.ExportInput(through.get_input_port(), "operator_command")
            builder.ExportOutput(through.get_output_port(), "blended_command")
        else:
            self._add_assistance(builder, mode == "bsc_sa")
        builder.BuildInto(self)
        self.set_name("shared_controller")

    def _add_assistance(self, builder: DiagramBuilder, adjust: bool) -> None:
        """Add and wire predictor, blender and (``adjust``) adjuster; export their ports."""
        shared = self.scenario.shared_control.to_params()
        period = self.scenario.control_period
        oracle = self.scenario.shared_control.intent_source == "oracle"
        kind = OracleIntentPredictor if oracle else IntentPredictor
        dead_band = self.scenario.hydraulics.dead_band
        intent = dataclasses.replace(shared.intent, valve_deadband=dead_band)
        predictor = builder.AddNamedSystem(
            "intent_predictor", kind(self.subgoals, intent, period=period)
        )
        if oracle:
            builder.ExportInput(predictor.GetInputPort("intended_goal"), "intended_goal")
        # the blender maps velocities to valve commands with the machine's own valve dead band
        blend = dataclasses.replace(shared.blend, valve_deadband=dead_band)
        blender = builder.AddNamedSystem("dsc_blender", DscBlender(blend, period=period))
        receivers = [predictor, blender]
        if adjust:
            adjuster = builder.AddNamedSystem(
                "subgoal_adjuster", SubgoalAdjuster(self.subgoals, shared.adjust, period=period)
            )
            receivers.append(adjuster)
            for name in ("target_index", "last_visited"):
                builder.Connect(predictor.GetOutputPort(name), adjuster.GetInputPort(name))
            builder.Connect(adjuster.GetOutputPort("subgoals"), predictor.GetInputPort("subgoals"))
            builder.Connect(adjuster.GetOutputPort("hold"), predictor.GetInputPort("hold"))
            builder.Connect(adjuster.GetOutputPort("hold"), blender.GetInputPort("hold"))
            self.adjuster = adjuster
        for name in ("target", "confidence"):
            builder.Connect(predictor.GetOutputPort(name), blender.GetInputPort(name))
        for name in ("operator_command", "state"):
            exported = builder.ExportInput(receivers[0].GetInputPort(name), name)
            for system in receivers[1:]:
                builder.ConnectInput(exported, system.GetInputPort(name))
        builder.ExportOutput(blender.GetOutputPort("blended_command"), "blended_command")
        sources = [(predictor, PREDICTOR_OUTPUTS), (blender, BLENDER_OUTPUTS)]
        if adjust:
            sources.append((self.adjuster, ADJUSTER_OUTPUTS))
        for system, names in sources:
            for name in names:
                builder.ExportOutput(system.GetOutputPort(name), name)
        self.predictor, self.blender = predictor, blender
