"""Meshcat overlays of the shared controller: subgoals, predicted target, AEHR, blend weight.

- Each subgoal is a sphere at its cutting-edge position by forward kinematics (joint space →
  workspace, as the paper's Figs. 1 and 15 draw subgoals as machine poses); the predicted
  target's sphere is replaced by a larger orange one.
- The AEHR (a box in joint space) is drawn as the workspace bounding box of the cutting edge
  over the box's 16 corners, while the adjuster holds (Remark 3).
- The blend weight p* is a green bar beside the machine whose height is p* (0.2 m = 1); it is
  grey and flat when assistance is off (``manual`` mode).

Only transforms and the ``visible`` property change after start-up, so all of it is kept in
Meshcat recordings (``time_in_recording``).
"""

from __future__ import annotations

import itertools

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Box, Meshcat, Rgba, Sphere
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem

from sc_drake.control.subgoals import SubgoalSet
from sc_drake.machine.kinematics import forward_kinematics
from sc_drake.systems.ports import eval_optional_finite

ROOT = "/shared_control"
BAR_HEIGHT = 0.2
BAR_XY = (-0.15, -0.30)


def subgoal_tip_positions(subgoals: np.ndarray) -> np.ndarray:
    """Cutting-edge positions of subgoals (K, 4) rad → (K, 3) m."""
    return forward_kinematics(np.asarray(subgoals, float)).bucket_tip


def aehr_workspace_box(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Workspace bounding box (min (3,), max (3,)) of the cutting edge over a joint box."""
    corners = np.array(list(itertools.product(*zip(lo, hi, strict=True))))
    tips = forward_kinematics(corners).bucket_tip
    return tips.min(axis=0), tips.max(axis=0)


class SharedControlVisualizer(LeafSystem):
    """Publishes the overlays at ``publish_period`` (inputs connected when available).

    Inputs: ``subgoals`` (abstract SubgoalSet; unconnected = the constructor's set),
    ``target_index`` (1), ``blend_weight`` (1), ``aehr`` (8: lo, hi; NaN = none).
    """

    def __init__(
        self,
        meshcat: Meshcat,
        subgoals,
        assistance: bool = True,
        publish_period: float = 1 / 16,
    ) -> None:
        super().__init__()
        self._meshcat = meshcat
        self._set0 = SubgoalSet.from_any(subgoals)
        self._k = self._set0.subgoals.shape[0]
        self._assistance = assistance
        self._subgoals_port = self.DeclareAbstractInputPort(
            "subgoals", AbstractValue.Make(self._set0)
        )
        self._target_port = self.DeclareVectorInputPort("target_index", 1)
        self._p_port = self.DeclareVectorInputPort("blend_weight", 1)
        self._aehr_port = self.DeclareVectorInputPort("aehr", 8)
        self.DeclarePeriodicPublishEvent(publish_period, 0.0, self._publish)
        self.DeclareForcedPublishEvent(self._publish)
        self.recording_time_offset = 0.0
        for i in range(self._k):
            meshcat.SetObject(f"{ROOT}/subgoal_{i}/marker", Sphere(0.012), Rgba(0.2, 0.5, 1, 0.8))
            meshcat.SetObject(f"{ROOT}/subgoal_{i}/target", Sphere(0.02), Rgba(1, 0.5, 0, 0.9))
            meshcat.SetProperty(f"{ROOT}/subgoal_{i}/target", "visible", False)
        meshcat.SetObject(f"{ROOT}/aehr", Box(1.0, 1.0, 1.0), Rgba(1, 0.85, 0.1, 0.25))
        meshcat.SetProperty(f"{ROOT}/aehr", "visible", False)
        color = Rgba(0.1, 0.8, 0.2, 0.9) if assistance else Rgba(0.5, 0.5, 0.5, 0.9)
        meshcat.SetObject(f"{ROOT}/blend_bar", Box(0.03, 0.03, BAR_HEIGHT), color)
        meshcat.SetObject(f"{ROOT}/blend_frame", Box(0.034, 0.034, 0.002), Rgba(0.1, 0.1, 0.1, 1.0))
        meshcat.SetTransform(
            f"{ROOT}/blend_frame", RigidTransform([BAR_XY[0], BAR_XY[1], BAR_HEIGHT])
        )
        self._aehr_size = None

    def _vector(self, port, context, default: float) -> np.ndarray:
        value = eval_optional_finite(self, port, context)
        return value if value is not None else np.array([default])

    def _publish(self, context) -> None:
        m = self._meshcat
        t = context.get_time() + self.recording_time_offset
        sg = self._subgoals_port.Eval(context) if self._subgoals_port.HasValue(context) else None
        sg = sg if sg is not None else self._set0
        tips = subgoal_tip_positions(sg.subgoals)
        target = int(self._vector(self._target_port, context, -1)[0])
        for i, p in enumerate(tips):
            pose = RigidTransform(p)
            m.SetTransform(f"{ROOT}/subgoal_{i}", pose, t)
            m.SetProperty(f"{ROOT}/subgoal_{i}/target", "visible", i == target, t)
        p_star = float(self._vector(self._p_port, context, 0.0)[0]) if self._assistance else 0.0
        p_star = min(max(p_star, 0.0), 1.0)
        # the bar rises out of the ground: its top is at p* × BAR_HEIGHT
        m.SetTransform(
            f"{ROOT}/blend_bar",
            RigidTransform([BAR_XY[0], BAR_XY[1], (p_star - 0.5) * BAR_HEIGHT]),
            t,
        )
        # NaN is the adjuster's 'no box' value
        box = (
            self._aehr_port.Eval(context)
            if self._aehr_port.HasValue(context)
            else np.array([np.nan])
        )
        active = box.size == 8 and np.all(np.isfinite(box))
        if active:
            lo, hi = aehr_workspace_box(box[:4], box[4:])
            size = np.maximum(hi - lo, 0.01)
            # a unit box scaled via its transform's rotation part is not recordable; use the
            # pose for the centre and re-send geometry only when the size changes noticeably
            if self._aehr_size is None or np.max(np.abs(self._aehr_size - size)) > 5e-3:
                m.SetObject(f"{ROOT}/aehr", Box(*size), Rgba(1, 0.85, 0.1, 0.25))
                self._aehr_size = size
            m.SetTransform(f"{ROOT}/aehr", RigidTransform(0.5 * (lo + hi)), t)
        m.SetProperty(f"{ROOT}/aehr", "visible", bool(active), t)
