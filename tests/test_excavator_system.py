"""System-level tests of the excavator diagram: plant + hydraulics."""

import dataclasses
import logging

import numpy as np
import pytest
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.analysis import Simulator

from sc_drake.machine.conventions import JOINT_NAMES
from sc_drake.machine.cylinders import CYLINDERS, JOINT_LOWER, JOINT_UPPER
from sc_drake.machine.hydraulics import HydraulicModel
from sc_drake.machine.kinematics import forward_kinematics
from sc_drake.machine.urdf_gen import excavator_urdf, site_urdf
from sc_drake.sim.builder import configure_parser, models_dir
from sc_drake.sim.scenario import Scenario
from sc_drake.sim.station import ExcavatorStation
from sc_drake.viz.meshcat import start_meshcat


def _sim(command, q0=None, scenario=None):
    sc = scenario or Scenario()
    if q0 is not None:
        sc = dataclasses.replace(sc, plant=dataclasses.replace(sc.plant, initial_q=tuple(q0)))
    ed = ExcavatorStation(sc)
    sim = Simulator(ed)
    ctx = sim.get_mutable_context()
    ed.GetInputPort("valve_command").FixValue(ctx, np.asarray(command, float))
    plant_ctx = ed.plant.GetMyContextFromRoot(ctx)
    return ed, sim, lambda: ed.plant.GetPositions(plant_ctx).copy()


def _flow_rate(model: HydraulicModel, k: int, q: np.ndarray, rate: float) -> float:
    """Flow (m³/s) that a measured joint rate implies at pose q."""
    arm = 1.0 if CYLINDERS[k] is None else float(CYLINDERS[k].moment_arm(q[k]))
    return rate * model.areas[k] * arm


@pytest.mark.parametrize("k", range(4), ids=JOINT_NAMES)
def test_full_command_moves_at_rated_rate(k):
    """A full command crosses the rated angle at the rated rate (3 %); other joints hold."""
    sc = Scenario()
    model = HydraulicModel(sc.hydraulics.to_params())
    q0 = np.array(sc.plant.initial_q)
    rated_angle = model.params.rated_angles[k]
    q0[k] = rated_angle - 0.25  # 0.25 rad before the rated angle: lag settled on arrival
    u = np.zeros(4)
    u[k] = 1.0
    ed, sim, q = _sim(u, q0, sc)
    t, q_prev = 0.0, q()
    crossing = None
    while t < 3.0:
        t += 0.01
        sim.AdvanceTo(t)
        qk = q()
        if q_prev[k] < rated_angle <= qk[k]:
            crossing = (t, qk)
            break
        q_prev = qk
    assert crossing is not None, "joint never reached its rated angle"
    t_c = crossing[0]
    sim.AdvanceTo(t_c + 0.02)
    q_after = q()
    sim2 = _sim(u, q0, sc)
    sim2[1].AdvanceTo(t_c - 0.02)
    q_before = sim2[2]()
    rate = (q_after[k] - q_before[k]) / 0.04
    assert rate == pytest.approx(model.params.rated_rates[k], rel=0.03)
    others = [j for j in range(4) if j != k]
    assert np.max(np.abs(q_after[others] - q0[others])) < 1e-3


def test_zero_command_holds_under_gravity():
    """Zero command: no joint drifts more than 1e-3 rad in 10 s under gravity."""
    for q0 in ([0.0, 0.35, 1.45, 1.2], [0.5, -0.6, 2.3, 0.2], [-1.0, 0.9, 0.6, -0.5]):
        _, sim, q = _sim(np.zeros(4), q0)
        sim.AdvanceTo(10.0)
        assert np.max(np.abs(q() - np.array(q0))) < 1e-3


def test_dead_band_and_spool_lag():
    """Inside the dead band nothing moves. The spool: 63 % of the steady rate after one tau
    (±10 %) at the actuator's rate output; the joint then runs at that rate (±5 %) by the next
    hydraulic update, whatever the plant step (the reference is held for one period)."""
    _, sim, q = _sim([0.05, -0.08, 0.09, -0.05])
    q0 = q()
    sim.AdvanceTo(2.0)
    assert np.max(np.abs(q() - q0)) < 1e-6

    sc = Scenario()
    tau, period = sc.hydraulics.spool_tau, sc.hydraulics.period
    ed, sim, _ = _sim([1.0, 0, 0, 0], None, sc)
    root = sim.get_context()
    plant_ctx = ed.plant.GetMyContextFromRoot(root)
    hydraulics = ed.GetSubsystemByName("hydraulics")
    rate = hydraulics.GetOutputPort("rate")
    hyd_ctx = hydraulics.GetMyContextFromRoot(root)
    sim.AdvanceTo(tau)
    r_tau = rate.Eval(hyd_ctx)[0]
    sim.AdvanceTo(np.ceil(tau / period - 1e-9) * period)
    v_next = ed.plant.GetVelocities(plant_ctx)[0]
    sim.AdvanceTo(1.0)
    v_ss, r_ss = ed.plant.GetVelocities(plant_ctx)[0], rate.Eval(hyd_ctx)[0]
    assert v_ss == pytest.approx(1.0, rel=0.01)  # the swing motor has no moment arm
    assert r_ss == pytest.approx(v_ss, rel=0.01)
    assert r_tau / r_ss == pytest.approx(1 - np.exp(-1), rel=0.10)
    assert v_next == pytest.approx(r_tau, rel=0.05)


def test_stroke_limits_stop_the_joint():
    """A sustained command stops each cylinder joint at its stroke limit, never beyond."""
    _, sim, q = _sim([0.0, 1.0, -1.0, 1.0])
    worst = np.zeros(4)
    for t in np.arange(0.1, 8.0, 0.1):
        sim.AdvanceTo(t)
        qq = q()
        worst = np.maximum(worst, np.maximum(qq - JOINT_UPPER, JOINT_LOWER - qq))
    qq = q()
    assert np.max(worst) < 1e-3
    assert qq[1] == pytest.approx(JOINT_UPPER[1], abs=1e-3)
    assert qq[2] == pytest.approx(JOINT_LOWER[2], abs=1e-3)
    assert qq[3] == pytest.approx(JOINT_UPPER[3], abs=1e-3)


def test_flow_sharing_slows_simultaneous_functions():
    """Four full commands at once: each function's flow is the pump ratio of its flow alone."""
    sc = Scenario()
    model = HydraulicModel(sc.hydraulics.to_params())
    ratio = model.q_pump / model.q_max.sum()
    q0 = np.array(model.params.rated_angles)
    u_all = np.array([1.0, 1.0, -1.0, -1.0])

    def measured_flows(command):
        _, sim, q = _sim(command, q0, sc)
        sim.AdvanceTo(0.30)
        qa = q()
        sim.AdvanceTo(0.36)
        qb = q()
        mid = 0.5 * (qa + qb)
        return np.array([_flow_rate(model, k, mid, (qb[k] - qa[k]) / 0.06) for k in range(4)])

    together = measured_flows(u_all)
    for k in range(4):
        alone = np.zeros(4)
        alone[k] = u_all[k]
        single = measured_flows(alone)[k]
        assert abs(together[k]) < abs(single)
        assert together[k] / single == pytest.approx(ratio, rel=0.03)


def test_bad_valve_command():
    """NaN is a clear error naming the port; values beyond ±1 are clipped (same as ±1)."""
    _, sim, _ = _sim([0.0, np.nan, 0.0, 0.0])
    with pytest.raises(
        ValueError,
        match=r"^HydraulicActuator input port 'valve_command' must be finite, got \[0.0, nan",
    ):
        sim.AdvanceTo(0.05)
    ed = ExcavatorStation()
    with pytest.raises(RuntimeError, match="size=4 for input port 'valve_command'"):
        ed.GetInputPort("valve_command").FixValue(ed.CreateDefaultContext(), [0, 0])
    _, sim_a, qa = _sim([0.0, 5.0, 0.0, 0.0])
    _, sim_b, qb = _sim([0.0, 1.0, 0.0, 0.0])
    sim_a.AdvanceTo(0.5)
    sim_b.AdvanceTo(0.5)
    np.testing.assert_array_equal(qa(), qb())


def test_urdf_parses_without_warnings_and_is_generated(caplog):
    """The shipped URDFs equal the generator's output and parse without Drake warnings."""
    assert (models_dir() / "excavator.urdf").read_text() == excavator_urdf()
    assert (models_dir() / "site.urdf").read_text() == site_urdf()
    plant = MultibodyPlant(0.005)
    with caplog.at_level(logging.WARNING, logger="drake"):
        parser = configure_parser(Parser(plant))
        parser.AddModels(url="package://sc_drake/excavator.urdf")
        parser.AddModels(url="package://sc_drake/site.urdf")
    assert not [r for r in caplog.records if r.levelno >= logging.WARNING]
    plant.Finalize()
    mass = sum(
        plant.get_body(b).default_mass()
        for b in plant.GetBodyIndices(plant.GetModelInstanceByName("excavator"))
    )
    assert 11.0 <= mass <= 13.0
    for name, lo, hi in zip(JOINT_NAMES, JOINT_LOWER, JOINT_UPPER, strict=True):
        joint = plant.GetJointByName(name)
        assert joint.position_lower_limits()[0] == pytest.approx(lo, abs=1e-9)
        assert joint.position_upper_limits()[0] == pytest.approx(hi, abs=1e-9)


def test_pure_kinematics_matches_plant():
    """machine.kinematics.forward_kinematics equals the plant's cutting-edge frame (1e-9 m)."""
    ed = ExcavatorStation()
    plant = ed.plant
    ctx = plant.CreateDefaultContext()
    edge = plant.GetFrameByName("cutting_edge")
    rng = np.random.default_rng(1)
    for _ in range(20):
        qq = rng.uniform(JOINT_LOWER, JOINT_UPPER)
        plant.SetPositions(ctx, qq)
        p = plant.CalcRelativeTransform(ctx, plant.world_frame(), edge).translation()
        np.testing.assert_allclose(forward_kinematics(qq).bucket_tip, p, atol=1e-9)


def test_every_body_in_meshcat():
    """Every body of the excavator and site, and the cylinders, appear in a headless Meshcat."""
    meshcat = start_meshcat()
    ed = ExcavatorStation(meshcat=meshcat)
    ctx = ed.CreateDefaultContext()
    ed.ForcedPublish(ctx)
    plant = ed.plant
    for model_name in ("excavator", "site"):
        inst = plant.GetModelInstanceByName(model_name)
        for b in plant.GetBodyIndices(inst):
            body = plant.get_body(b)
            if body.name() == "cutting_edge":
                continue  # a frame-only link with no geometry
            path = f"/drake/visualizer/{model_name}/{body.name()}"
            assert meshcat.HasPath(path), path
    for name in ("boom", "stick", "bucket"):
        assert meshcat.HasPath(f"/cylinders/{name}/barrel")
        assert meshcat.HasPath(f"/cylinders/{name}/rod")
