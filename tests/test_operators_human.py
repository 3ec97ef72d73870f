"""Tests of sc_drake.operators.human (and its motor model and records) against a pure-numpy
stand-in machine."""

from dataclasses import dataclass, field

import numpy as np
import pytest

from sc_drake.machine.conventions import NOMINAL_RATES
from sc_drake.machine.cylinders import JOINT_LOWER, JOINT_UPPER
from sc_drake.machine.kinematics import DEFAULT_GEOMETRY, cutting_edge, forward_kinematics
from sc_drake.operators.belief import MachineBelief
from sc_drake.operators.human import DONE_PHASE, HumanOperator, joint_tolerances
from sc_drake.operators.motor import min_jerk, sample_reaction_time
from sc_drake.operators.params import SKILLED, novice, with_overrides
from sc_drake.operators.plan import PHASES, FlatTerrain
from sc_drake.operators.records import TARGET_COLUMNS, target_rows

DT = 0.01
Q_HOME = np.array([0.0, 0.6, 1.3, 0.6])
V_MAX = np.array(NOMINAL_RATES)
NOVICE_SEEDS = range(10)


class StandInMachine:
    """Valve spool lag + dead band + rate v_max·u integration + joint limits (test stand-in).

    ``upper``/``lower`` may be narrower than the real limits (a blocked joint), ``stuck``
    ignores every command, and ``assist`` (rad/s, shape (4,)) adds motion the operator did not
    command (a stand-in for an assisting controller).
    """

    def __init__(self, q0=Q_HOME, lower=JOINT_LOWER, upper=JOINT_UPPER, stuck=False, assist=None):
        self.q = np.array(q0, dtype=float)
        self.v = np.zeros(4)
        self.spool = np.zeros(4)
        self.lower, self.upper = np.asarray(lower, float), np.asarray(upper, float)
        self.stuck = stuck
        self.assist = np.zeros(4) if assist is None else np.asarray(assist, float)

    def step(self, u):
        if self.stuck:
            self.v = np.zeros(4)
            return
        self.spool += (u - self.spool) * (1.0 - np.exp(-DT / 0.05))
        opening = np.sign(self.spool) * np.clip((np.abs(self.spool) - 0.1) / 0.9, 0.0, 1.0)
        q_new = np.clip(self.q + (V_MAX * opening + self.assist) * DT, self.lower, self.upper)
        self.v = (q_new - self.q) / DT
        self.q = q_new


class DeepeningTerrain:
    """Test stand-in view: flat at ``level``; the test lowers ``level`` to deepen the trench."""

    def __init__(self, level: float) -> None:
        self.level = level
        self.xs = np.linspace(0.25, 0.85, 7)
        self.ys = np.linspace(-0.2, 0.2, 5)

    @property
    def heights(self):
        return np.full((self.xs.size, self.ys.size), self.level)

    def height_at(self, x, y):
        return self.level


@dataclass
class Run:
    """Logged closed-loop run of an operator with a stand-in machine."""

    records: list
    u: np.ndarray
    q: np.ndarray
    drift: list = field(default_factory=list)


def run(skill, seed, machine=None, terrain=None, cycles=3, t_max=400.0, deepen_per_cycle=0.0):
    """Close the loop operator → stand-in machine until `cycles` cycles or `t_max`."""
    op = HumanOperator(skill, dt=DT, max_cycles=cycles)
    st = op.initial_state(seed)
    m = machine if machine is not None else StandInMachine()
    view = terrain if terrain is not None else FlatTerrain(-0.02)
    us, qs = [], []
    for _ in range(int(t_max / DT)):
        n_done = st.cycle
        u = op.step(st, m.q, m.v, view)
        if deepen_per_cycle and st.cycle > n_done:
            view.level -= deepen_per_cycle
        m.step(u)
        us.append(u)
        qs.append(m.q.copy())
        if st.phase == DONE_PHASE:
            break
    return Run(list(st.records), np.array(us), np.array(qs))


@pytest.fixture(scope="module")
def skilled_run():
    return run(SKILLED, seed=0)


@pytest.fixture(scope="module")
def novice_runs():
    return [run(novice(s), seed=s) for s in NOVICE_SEEDS]


def _phase(record, name):
    return next(p for p in record.phases if p.phase == name)


def test_skilled_completes_three_cycles_reaching_every_goal(skilled_run):
    """The skilled operator completes 3 cycles, reaching dig, scoop and dump goals in tolerance."""
    recs = skilled_run.records
    assert [r.outcome for r in recs] == ["completed"] * 3
    for r in recs:
        assert [p.phase for p in r.phases] == list(PHASES)
        for p in r.phases:
            assert p.outcome == "reached", (r.index, p.phase)
            # the dump is reached, then held open for the dwell (the pose may wander a little)
            k = 2.0 if p.phase == "dump" else 1.0
            seen, goal = forward_kinematics(p.q_end), forward_kinematics(p.final_target)
            d_tip = np.linalg.norm(seen.bucket_tip - goal.bucket_tip)
            assert d_tip <= k * SKILLED.position_tolerance
            assert abs(seen.bucket_pitch - goal.bucket_pitch) <= k * SKILLED.pitch_tolerance
        # the stand-in really went there: the edge below the surface in the scoop, over the
        # truck when dumping
        assert forward_kinematics(_phase(r, "scoop").q_end).bucket_tip[2] < -0.02
        dump = _phase(r, "dump")
        assert dump.q_end[0] == pytest.approx(np.pi / 2, abs=2 * dump.tolerance[0])


def test_novices_complete_cycles_slower_and_less_consistently(skilled_run, novice_runs):
    """Ten novices all complete cycles; their cycle times are longer and more spread out."""
    sk_times = np.array([r.duration for r in skilled_run.records])
    nv_times = []
    for res in novice_runs:
        assert [r.outcome for r in res.records] == ["completed"] * 3
        nv_times += [r.duration for r in res.records]
    nv_times = np.array(nv_times)
    assert nv_times.mean() > 1.5 * sk_times.mean()
    assert nv_times.std() > 3 * sk_times.std()
    assert nv_times.std() / nv_times.mean() > sk_times.std() / sk_times.mean()


def test_commands_stay_within_the_lever_range(skilled_run, novice_runs):
    """No command of any operator ever leaves [-1, 1]."""
    for res in [skilled_run, *novice_runs]:
        assert np.all(np.isfinite(res.u))
        assert np.max(np.abs(res.u)) <= 1.0


def test_skilled_moves_levers_together_novices_one_at_a_time(skilled_run, novice_runs):
    """The skilled operator drives more joints at once than any one-lever novice."""

    def mean_active(res):
        return np.mean(
            np.count_nonzero(np.abs(res.u) > 0.3, axis=1)[np.any(np.abs(res.u) > 0.3, 1)]
        )

    sk = mean_active(skilled_run)
    for seed, res in zip(NOVICE_SEEDS, novice_runs, strict=True):
        if novice(seed).max_active_joints == 1:
            assert mean_active(res) < sk


def test_novices_overshoot_and_correct_more(skilled_run, novice_runs):
    """Novices overshoot their goals by more and make more patience corrections."""

    def overshoot(res):
        worst = []
        t = np.arange(len(res.q)) * DT
        for r in res.records:
            for p in r.phases:
                sel = (t >= p.start_time) & (t <= p.end_time)
                q0 = res.q[sel][0]
                big = np.abs(p.target.q - q0) > 0.2
                sign = np.sign(p.target.q - q0)
                past = np.max((res.q[sel] - p.target.q) * sign, axis=0)
                worst += list(np.clip(past[big], 0.0, None))
        return np.mean(worst)

    assert np.mean([overshoot(r) for r in novice_runs]) > 2 * overshoot(skilled_run)
    corrections = [sum(p.corrections for r in res.records for p in r.phases) for res in novice_runs]
    sk = sum(p.corrections for r in skilled_run.records for p in r.phases)
    assert np.mean(corrections) > sk


def test_target_rows_list_every_phase_with_its_own_target(skilled_run):
    """target_rows has one row per phase entered, carrying the record's own joint targets."""
    rows = target_rows(skilled_run.records)
    assert len(rows) == 3 * len(PHASES)
    assert all(tuple(r) == TARGET_COLUMNS for r in rows)
    for row, (rec, ph) in zip(
        rows, [(r, p) for r in skilled_run.records for p in r.phases], strict=True
    ):
        assert (row["cycle"], row["phase"]) == (rec.index, ph.phase)
        assert [row[f"target_{n}"] for n in ("swing", "boom", "stick", "bucket")] == list(
            ph.target.q
        )
        assert row["end_time"] >= row["start_time"]
    assert np.isfinite(rows[1]["surface_z"]) and np.isnan(rows[3]["surface_z"])


def test_same_seed_replays_and_different_seeds_differ():
    """The same operator and seed give an identical command sequence; another seed does not."""
    a = run(SKILLED, seed=1, cycles=1)
    b = run(SKILLED, seed=1, cycles=1)
    c = run(SKILLED, seed=2, cycles=1)
    np.testing.assert_array_equal(a.u, b.u)
    n = min(len(a.u), len(c.u))
    assert not np.array_equal(a.u[:n], c.u[:n])
    d, e = run(novice(3), seed=3, cycles=1), run(novice(4), seed=4, cycles=1)
    assert not np.array_equal(d.u[: min(len(d.u), len(e.u))], e.u[: min(len(d.u), len(e.u))])


def test_stuck_machine_ends_each_cycle_by_timeout():
    """A machine that ignores the levers ends every cycle as a recorded timeout, never a hang."""
    res = run(SKILLED, seed=0, machine=StandInMachine(stuck=True), cycles=2)
    assert [r.outcome for r in res.records] == ["timeout", "timeout"]
    for r in res.records:
        assert r.duration == pytest.approx(SKILLED.phase_timeout, abs=2 * DT)
        assert r.phases[-1].outcome == "timeout"
        assert r.phases[-1].corrections >= SKILLED.max_corrections
    assert len(res.u) * DT < 2 * SKILLED.phase_timeout + 1.0


def test_unreachable_goal_ends_the_cycle_by_timeout():
    """A swing blocked far short of the truck stops the cycle at swing_to_truck by timeout."""
    upper = JOINT_UPPER.copy()
    upper[0] = 0.2
    for skill, seed in ((SKILLED, 0), (novice(2), 2)):
        res = run(skill, seed, machine=StandInMachine(upper=upper), cycles=1)
        (rec,) = res.records
        assert rec.outcome == "timeout"
        assert rec.phases[-1].phase == "swing_to_truck"
        assert rec.phases[-1].outcome == "timeout"


def test_held_back_machine_is_accepted_by_patience():
    """A swing held back near the truck is accepted after patience and the cycle goes on."""
    upper = JOINT_UPPER.copy()
    upper[0] = 1.4  # 89 % of the way to the truck (pi/2), the bucket still over the bed
    for skill, seed in ((SKILLED, 0), (novice(2), 2)):
        res = run(skill, seed, machine=StandInMachine(upper=upper), cycles=1)
        (rec,) = res.records
        assert rec.outcome == "completed"
        swing = _phase(rec, "swing_to_truck")
        assert swing.outcome == "accepted"
        assert swing.corrections == skill.max_corrections
        assert swing.end_time - swing.start_time < skill.phase_timeout


def test_manual_machine_never_moves_the_goal(skilled_run, novice_runs):
    """With a machine that does what the levers say, no reliance drift appears in any goal."""
    for res in [skilled_run, *novice_runs]:
        for r in res.records:
            for p in r.phases:
                np.testing.assert_array_equal(p.final_target, p.target.q)


def test_operators_partly_go_along_with_an_assisting_machine_novices_more():
    """Uncommanded bucket motion shifts the goal its way, by more for novices, within bounds."""
    assist = np.array([0.0, 0.0, 0.0, 0.15])

    def mean_drift(skill, seed):
        res = run(skill, seed, machine=StandInMachine(assist=assist), cycles=1)
        d = [p.final_target[3] - p.target.q[3] for r in res.records for p in r.phases]
        assert np.all(np.abs(d) <= skill.max_reliance_drift + 1e-12)
        return np.mean(d)

    sk = mean_drift(SKILLED, 0)
    nv = [mean_drift(novice(s), s) for s in range(5)]
    assert sk > 0
    assert min(nv) > sk


def test_dig_goals_follow_a_deepening_trench():
    """As the stand-in trench deepens each cycle, the insertion goals go deeper with it."""
    view = DeepeningTerrain(-0.02)
    res = run(SKILLED, 0, terrain=view, cycles=4, deepen_per_cycle=0.03)
    z = np.array([r.dig_tip_z for r in res.records])
    surfaces = np.array([_phase(r, "insert").target.surface_z for r in res.records])
    np.testing.assert_allclose(surfaces, [-0.02, -0.05, -0.08, -0.11])
    assert np.all(np.diff(z) < -0.02)
    np.testing.assert_allclose(z - surfaces, -SKILLED.penetration, atol=4 * 0.004)


def test_dig_goals_are_deeper_in_a_deeper_trench_for_novices_too():
    """On average over novices, a 0.05 m deeper trench gives dig goals ≈ 0.05 m deeper."""
    dz = []
    for s in range(4):
        a = run(novice(s), s, terrain=FlatTerrain(-0.02), cycles=1)
        b = run(novice(s), s, terrain=FlatTerrain(-0.07), cycles=1)
        dz.append(b.records[0].dig_tip_z - a.records[0].dig_tip_z)
    assert np.mean(dz) == pytest.approx(-0.05, abs=0.01)


def test_neuromuscular_lag_is_first_order():
    """A saturated constant intent reaches the lever as 1 - (1 - α)^n, α = 1 - exp(-dt/T_N)."""
    quiet = with_overrides(novice(0), noise_base=0.0, noise_gain=0.0)
    op = HumanOperator(quiet, dt=DT)
    st = op.initial_state(0)
    q = Q_HOME + np.array([-1.5, 0.0, 0.0, 0.0])  # far from the goal: the swing lever saturates
    m = StandInMachine(q0=q, stuck=True)
    levers = np.array([op.step(st, m.q, m.v, FlatTerrain(-0.02)) for _ in range(150)])
    lever = levers[:, 0]
    k0 = int(np.flatnonzero(lever > 0)[0])
    alpha = 1.0 - np.exp(-DT / quiet.neuromuscular_lag)
    n = np.arange(1, 40)
    np.testing.assert_allclose(lever[k0 : k0 + 39], 1.0 - (1.0 - alpha) ** n, rtol=1e-12)
    # nothing moves before the reaction time has elapsed
    assert k0 * DT >= 0.5 * quiet.reaction_time


def test_feedback_gain_is_the_crossover_gain():
    """For a small held error e the steady lever is (ω_c / v_max) e (γ = 1, no compensation)."""
    linear = with_overrides(
        novice(1),
        noise_base=0.0,
        noise_gain=0.0,
        lever_gamma=1.0,
        deadband_compensation=0.0,
        patience=10.0,
    )
    op = HumanOperator(linear, dt=DT)
    st = op.initial_state(0)
    view = FlatTerrain(-0.02)
    op.step(st, Q_HOME, np.zeros(4), view)
    e = 0.05  # beyond the boom's tolerance (≤ pitch_tolerance), small enough not to saturate
    q = st.target.copy()
    q[1] -= e  # only the boom is off its goal (the machine is held there)
    u = np.array([op.step(st, q, np.zeros(4), view) for _ in range(400)])
    k0 = int(np.flatnonzero(u[:, 1] > 0)[0])
    alpha = 1.0 - np.exp(-DT / linear.neuromuscular_lag)
    n = np.arange(1, len(u) - k0 + 1)
    expected = linear.crossover_frequency / V_MAX[1] * e * (1.0 - (1.0 - alpha) ** n)
    np.testing.assert_allclose(u[k0:, 1], expected, rtol=1e-12)
    np.testing.assert_allclose(u[:, [0, 2, 3]], 0.0)


def test_lever_noise_has_the_documented_standard_deviation():
    """With the levers released, the lever noise std equals σ₀ whatever the period."""
    for dt in (0.01, 0.02):
        skill = with_overrides(novice(5), phase_timeout=0.05, cycle_timeout=0.05)
        op = HumanOperator(skill, dt=dt, max_cycles=1)
        st = op.initial_state(0)
        view = FlatTerrain(-0.02)
        levers = [op.step(st, Q_HOME, np.zeros(4), view) for _ in range(40000)]
        assert st.phase == DONE_PHASE
        tail = np.array(levers[2000:])
        assert np.std(tail) == pytest.approx(skill.noise_base, rel=0.08)


def test_reaction_times_have_the_documented_mean_and_spread():
    """Sampled reaction times have mean reaction_time and CV reaction_time_cv (lognormal)."""
    skill = novice(6)
    rng = np.random.default_rng(0)
    rts = np.array(
        [
            sample_reaction_time(skill.reaction_time, skill.reaction_time_cv, rng)
            for _ in range(20000)
        ]
    )
    assert rts.mean() == pytest.approx(skill.reaction_time, rel=0.02)
    assert rts.std() / rts.mean() == pytest.approx(skill.reaction_time_cv, rel=0.05)


def test_scalar_cutting_edge_matches_forward_kinematics():
    """kinematics.cutting_edge (the operator's per-step edge) agrees with forward_kinematics."""
    rng = np.random.default_rng(1)
    for _ in range(50):
        q = JOINT_LOWER + (JOINT_UPPER - JOINT_LOWER) * rng.random(4)
        pts = forward_kinematics(q)
        x, y, z, c, s, pitch = cutting_edge(q.tolist(), DEFAULT_GEOMETRY)
        np.testing.assert_allclose([x, y, z], pts.bucket_tip, atol=1e-12)
        assert pitch == pytest.approx(float(pts.bucket_pitch), abs=1e-12)
        assert (c, s) == pytest.approx((np.cos(q[0]), np.sin(q[0])), abs=1e-15)


def test_joint_tolerances_are_the_edge_and_tilt_tolerances_in_joint_angles():
    """A joint error of tol_i moves the edge by ≤ the position tolerance and tilts ≤ pitch tol."""
    q = np.array([0.0, 0.36, 1.31, 0.45])
    tol = joint_tolerances(q, 0.012, 0.05)
    base = forward_kinematics(q)
    for i in range(4):
        dq = np.zeros(4)
        dq[i] = tol[i]
        moved = forward_kinematics(q + dq)
        d_tip = np.linalg.norm(moved.bucket_tip - base.bucket_tip)
        d_pitch = abs(moved.bucket_pitch - base.bucket_pitch)
        assert d_tip <= 0.012 * 1.01 and d_pitch <= 0.05 + 1e-12
        # and one of the two limits is the binding one
        assert d_tip == pytest.approx(0.012, rel=0.01) or d_pitch == pytest.approx(0.05)
    # the swing's share is the edge tolerance over the edge's radius
    radius = np.hypot(*base.bucket_tip[:2])
    assert tol[0] == pytest.approx(0.012 / radius, rel=1e-4)
    with pytest.raises(ValueError, match="tolerance"):
        joint_tolerances(q, 0.0, 0.05)


def test_minimum_jerk_profile():
    """s(τ) = 10τ³ - 15τ⁴ + 6τ⁵: s(0)=0, s(½)=½, s(1)=1, peak ds/dτ = 1.875 at τ = ½."""
    assert min_jerk(0.0) == (0.0, 0.0)
    assert min_jerk(0.5) == pytest.approx((0.5, 1.875))
    assert min_jerk(1.0) == pytest.approx((1.0, 0.0))
    assert min_jerk(0.25)[0] == pytest.approx(10 / 64 - 15 / 256 + 6 / 1024)
    assert min_jerk(2.0) == pytest.approx((1.0, 0.0))


def test_bad_inputs_raise():
    """Wrong shapes, NaNs and bad construction arguments raise ValueErrors naming the input."""
    op = HumanOperator(SKILLED)
    st = op.initial_state(0)
    view = FlatTerrain()
    with pytest.raises(ValueError, match="q must"):
        op.step(st, np.zeros(3), np.zeros(4), view)
    with pytest.raises(ValueError, match="v must"):
        op.step(st, Q_HOME, np.full(4, np.nan), view)
    with pytest.raises(ValueError, match="bucket_load"):
        op.step(st, Q_HOME, np.zeros(4), view, bucket_load=float("nan"))
    with pytest.raises(ValueError, match="dt"):
        HumanOperator(SKILLED, dt=0.0)
    with pytest.raises(ValueError, match="seed"):
        op.initial_state(-2)
    with pytest.raises(ValueError, match="v_max"):
        MachineBelief(v_max=(1.0, 0.0, 1.0, 1.0))
    with pytest.raises(ValueError, match="max_cycles"):
        HumanOperator(SKILLED, max_cycles=0)


# --- tempo: intermittent control, reversal pauses, pauses, one function, partial levers ------


def _intents(skill, seed=3, cycles=1, t_max=200.0):
    """Run ``skill`` on the stand-in machine and record its lever intent (before noise and
    lag) at every step: (run, intents (N, 4))."""
    op = HumanOperator(skill, dt=DT, max_cycles=cycles)
    seen = []
    inner = op._tempo_intent

    def record(state, t, q_seen):
        out = inner(state, t, q_seen)
        seen.append(tuple(out))
        return out

    op._tempo_intent = record
    st = op.initial_state(seed)
    m, view = StandInMachine(), FlatTerrain(-0.02)
    for _ in range(int(t_max / DT)):
        m.step(op.step(st, m.q, m.v, view))
        if st.phase == DONE_PHASE:
            break
    return st, np.array(seen)


def _runs(x):
    """Lengths of the runs of equal rows of x (N, 4)."""
    change = np.flatnonzero(np.any(x[1:] != x[:-1], axis=1)) + 1
    edges = np.concatenate([[0], change, [len(x)]])
    return np.diff(edges)


def test_intermittent_operator_holds_its_intent_between_revisions():
    """With a 0.28 s revision interval the intent changes at most every 28 steps, except where a
    new goal is acted on at once; continuously revised, it changes far more often."""
    base = novice(3)
    _, cont = _intents(base)
    _, held = _intents(with_overrides(base, intermittent_period=0.28))
    moving = _runs(held)[:-1]
    assert np.mean(moving >= 28) >= 0.8, np.percentile(moving, [10, 50])
    assert np.mean(_runs(cont)[:-1] >= 28) < 0.2


def test_reversing_lever_pauses_first():
    """A lever whose intended direction reverses is held at zero for the reversal pause: the
    gap between opposite non-zero intents of a joint is at least 0.4 s (40 steps). Without the
    pause some reversals are direct."""

    def shortest_reversal_gap(x):
        gaps = []
        for j in range(4):
            nz = np.flatnonzero(x[:, j] != 0.0)
            for a, b in zip(nz[:-1], nz[1:], strict=True):
                if np.sign(x[a, j]) != np.sign(x[b, j]):
                    gaps.append(b - a)
        return min(gaps)

    base = with_overrides(novice(3), max_active_joints=2)
    _, plain = _intents(base)
    _, paused = _intents(with_overrides(base, reversal_pause=0.4))
    assert shortest_reversal_gap(plain) < 40
    assert shortest_reversal_gap(paused) >= 40


def test_partial_lever_use_caps_the_deflection():
    """lever_limit 0.7: no intended deflection beyond 0.7; without it the novice's levers reach
    full deflection."""
    _, full = _intents(novice(3))
    _, partial = _intents(with_overrides(novice(3), lever_limit=0.7))
    assert np.abs(full).max() == pytest.approx(1.0)
    assert np.abs(partial).max() == pytest.approx(0.7)


def test_single_function_share_moves_one_lever_at_a_time():
    """A two-lever novice with single_function_share 1 never moves two levers at once; with
    share 0 it does, and with 0.5 it does less than with 0."""

    def two_share(x):
        return np.mean(np.count_nonzero(x, axis=1) >= 2)

    base = with_overrides(novice(3), max_active_joints=2)
    shares = {
        s: two_share(_intents(with_overrides(base, single_function_share=s))[1])
        for s in (0.0, 0.5, 1.0)
    }
    assert shares[1.0] == 0.0 and shares[0.0] > 0.05
    assert shares[0.5] < shares[0.0]


def test_pause_share_adds_idle_time():
    """pause_share 0.3 adds a pause of 0.3 / 0.7 of the time acted in each phase: the cycle
    takes at least 1.25 times as long, and the share of steps with every lever released rises
    by at least 0.1 (measured: 0.25 to 0.39 for this novice)."""
    st0, x0 = _intents(novice(3))
    st1, x1 = _intents(with_overrides(novice(3), pause_share=0.3))
    t0 = st0.records[0].end_time - st0.records[0].start_time
    t1 = st1.records[0].end_time - st1.records[0].start_time
    assert t1 >= 1.25 * t0
    idle0 = np.mean(~np.any(x0 != 0.0, axis=1))
    idle1 = np.mean(~np.any(x1 != 0.0, axis=1))
    assert idle1 >= idle0 + 0.1, (idle0, idle1)


def test_tempo_values_are_validated():
    with pytest.raises(ValueError, match="pause_share"):
        with_overrides(novice(3), pause_share=1.0)
    with pytest.raises(ValueError, match="lever_limit"):
        with_overrides(novice(3), lever_limit=0.0)
    with pytest.raises(ValueError, match="single_function_share"):
        with_overrides(novice(3), single_function_share=1.5)
    with pytest.raises(ValueError, match="reversal_pause"):
        with_overrides(novice(3), reversal_pause=-0.1)


class AttenuatingMachine(StandInMachine):
    """A machine that passes ``scale`` of each lever to its valves (eq. 10 with p* = 1 −
    scale and u_a = 0: a lever of 0.3 becomes 0.06, inside the dead band), and that first moves
    the bucket by itself for ``steer_s`` seconds (the operator sees it steer)."""

    def __init__(self, scale=0.2, steer_s=1.0, **kw):
        super().__init__(**kw)
        self.scale, self.steer_steps, self.k = scale, int(steer_s / DT), 0

    def step(self, u):
        self.assist = np.array([0.0, 0.0, 0.0, 0.3 if self.k < self.steer_steps else 0.0])
        self.k += 1
        super().step(self.scale * np.asarray(u))


def _first_phases(skill, seed, t_max):
    """The phases an operator ended against an :class:`AttenuatingMachine` within ``t_max``."""
    op = HumanOperator(skill, dt=DT, max_cycles=1)
    st = op.initial_state(seed)
    m = AttenuatingMachine()
    view = FlatTerrain(-0.02)
    for _ in range(int(t_max / DT)):
        m.step(op.step(st, m.q, m.v, view))
    return [p for r in st.records for p in r.phases] + list(st.phase_log)


@pytest.mark.parametrize("seed", [2, 3])
def test_a_held_novice_pushes_harder_then_accepts_the_held_pose(seed):
    """Against a machine that passes a fifth of each lever, a novice is held at its first goal;
    it pushes harder, then accepts the pose the machine holds, well inside the phase timeout;
    without the two behaviours it keeps correcting until the phase times out."""
    skill = novice(seed)
    first = _first_phases(skill, seed, 35.0)[0]
    assert (first.phase, first.outcome, first.reason) == ("position", "accepted", "held")
    assert first.end_time - first.start_time < 15.0
    off = with_overrides(skill, held_gain=1.0, accept_when_held=False)
    first_off = _first_phases(off, seed, 35.0)[0]
    assert (first_off.phase, first_off.outcome) == ("position", "timeout")


def test_pushing_harder_raises_the_held_levers():
    """The corrections of a held stall multiply the gain of the held levers: the largest lever
    of the first held phase, after its first held correction, is larger than before it."""
    skill = with_overrides(novice(2), accept_when_held=False)
    res = run(skill, 2, machine=AttenuatingMachine(), cycles=1, t_max=60.0)
    off = with_overrides(skill, held_gain=1.0)
    res_off = run(off, 2, machine=AttenuatingMachine(), cycles=1, t_max=60.0)
    assert np.abs(res.u).mean() > 1.2 * np.abs(res_off.u).mean()


def test_one_tick_of_unexplained_motion_is_not_the_machine_moving_by_itself():
    """Motion the levers do not explain must last ``persistence`` before the operator takes it
    as the machine's own (so one tick of coupling never leads to a reliance acceptance)."""
    skill = novice(2)
    op = HumanOperator(skill, dt=DT, max_cycles=1)
    st = op.initial_state(0)
    view = FlatTerrain(-0.02)
    q = np.array(Q_HOME, dtype=float)
    for _ in range(100):  # released levers, machine still: nothing unexplained
        op.step(st, q, np.zeros(4), view)
    assert st.machine_moved_at == -np.inf
    op.step(st, q, np.array([0.09, 0.0, 0.0, 0.0]), view)  # one tick of a swing it did not command
    for _ in range(5):
        op.step(st, q, np.zeros(4), view)
    assert st.machine_moved_at == -np.inf
    steps = int(round(op.machine.persistence / DT)) + op.delay_steps + 2
    for _ in range(steps):  # a motion that lasts
        op.step(st, q, np.array([0.09, 0.0, 0.0, 0.0]), view)
    assert st.machine_moved_at > -np.inf


def _in_a_phase(skill):
    """An operator five steps into its first phase at the home pose, with a tolerance of 0.01
    rad on every joint: (operator, state, terrain view, home pose)."""
    op = HumanOperator(skill, dt=DT, max_cycles=1)
    st = op.initial_state(0)
    view = FlatTerrain(-0.02)
    q0 = Q_HOME.copy()
    for _ in range(5):
        op.step(st, q0, np.zeros(4), view)
    st.tolerance = np.full(4, 0.01)
    st.phase_q0 = tuple(q0.tolist())
    return op, st, view, q0


def _stall_outcome(skill, moved_at_offset):
    """The stall rule on a pose whose summed time-to-go covers 90 % of the way but whose swing
    covered 20 % of its own, 0.24 rad from the goal (beyond ``max_reliance_drift``), once the
    corrections are spent; the machine last seen moving by itself ``moved_at_offset`` s after
    the phase began (None: never). Returns the phase index after the check and its record."""
    op, st, view, q0 = _in_a_phase(skill)
    vs, vb = op._v_max_list[0], op._v_max_list[1]
    # swing 0.3 rad, boom b rad, with 0.24 / vs = 0.1 (0.3 / vs + b / vb): summed covered 0.9
    b = (0.24 / vs / 0.1 - 0.3 / vs) * vb
    goal = q0 + np.array([0.3, b, 0.0, 0.0])
    st.target = st.own_target = goal
    st.initial_distance = op._distance(st, tuple(q0.tolist()))
    q_seen = tuple((q0 + np.array([0.06, b, 0.0, 0.0])).tolist())
    st.best_distance = op._distance(st, q_seen)  # no progress since last_progress
    t = st.phase_start + 20.0
    st.last_progress, st.react_until = st.phase_start, 0.0
    st.motion_from = st.phase_start  # its own movement began with the phase
    st.corrections = skill.max_corrections
    st.machine_moved_at = -np.inf if moved_at_offset is None else st.phase_start + moved_at_offset
    phase = st.phase
    op._check_progress(st, t, q_seen, view, None)
    return phase, st.phase, (st.phase_log[-1] if st.phase_log else None), st.corrections


def test_a_pose_short_on_one_joint_is_not_accepted_from_a_machine_seen_steering():
    """With ``each_joint_when_steered`` on: the stall rule accepts a pose whose summed
    time-to-go covered the accept fraction; once the machine was seen moving by itself in the
    phase, every joint must have covered it (or the pose lie within max_reliance_drift of the
    operator's own goal): the operator neither accepts nor starts a new plan (its corrections
    stay as they were). With ``each_joint_when_steered`` off (the default), or a machine never
    seen moving, it accepts."""
    skill = with_overrides(
        novice(2), max_reliance_drift=0.1, accept_fraction=0.5, each_joint_when_steered=True
    )
    before, after, rec, _ = _stall_outcome(skill, None)
    assert after == before + 1 and (rec.outcome, rec.reason) == ("accepted", "stall")
    before, after, rec, corrections = _stall_outcome(skill, 1.0)
    assert after == before and rec is None and corrections == skill.max_corrections
    off = with_overrides(skill, each_joint_when_steered=False)
    before, after, rec, _ = _stall_outcome(off, 1.0)
    assert after == before + 1 and (rec.outcome, rec.reason) == ("accepted", "stall")
    # near its own goal on every joint, the steered pose is accepted
    near = with_overrides(skill, max_reliance_drift=0.3)
    before, after, rec, _ = _stall_outcome(near, 1.0)
    assert after == before + 1 and rec.outcome == "accepted"


def _led_stall_corrections(skill, revised: bool, way: float = 1.0):
    """The patience rule on an operator that re-planned and whose reaction time ended half its
    (reliance-shortened) wait ago, with progress seen during the reaction time, two waits ago,
    and the machine seen moving by itself just now; ``revised``: its levers were revised after
    the reaction time ended, one and a half waits ago. The pose is ``way`` rad of swing from
    the operator's own goal. Returns the corrections after one check (0: no stall judged)."""
    op, st, view, q0 = _in_a_phase(skill)
    st.target = st.own_target = q0 + np.array([way, 0.0, 0.0, 0.0])
    q_seen = tuple(q0.tolist())
    st.initial_distance = st.best_distance = op._distance(st, q_seen)
    t = st.phase_start + 10.0
    wait = skill.patience * (1.0 - skill.reliance)
    st.react_until = t - 0.5 * wait
    st.last_progress = t - 2.0 * wait
    st.motion_from = t - 1.5 * wait if revised else np.inf
    st.machine_moved_at = t - DT
    st.corrections = 0
    op._check_progress(st, t, q_seen, view, None)
    return st.corrections


def test_a_stall_is_judged_from_the_operators_own_movement_on():
    """With ``stall_after_own_motion`` (the default), while the machine is seen moving by
    itself, progress seen during the operator's reaction time does not start its stall clock:
    until its levers are revised after the reaction time there is no stall, and from that
    revision on the shortened wait applies. Off, the clock runs from the last progress and the
    operator corrects before it has moved."""
    skill = with_overrides(novice(2), reliance=0.9, patience=2.0, max_corrections=5)
    assert _led_stall_corrections(skill, revised=False) == 0
    assert _led_stall_corrections(skill, revised=True) == 1
    off = with_overrides(skill, stall_after_own_motion=False)
    assert _led_stall_corrections(off, revised=False) == 1


def test_the_machine_can_be_waited_for_only_near_the_own_goal():
    """With ``wait_within_drift`` on (off by default) reliance shortens the wait only while the
    pose lies within ``max_reliance_drift`` of the operator's own goal: 1 rad from the goal
    (beyond the drift), one and a half shortened waits of the operator's own movement are no
    stall; within the drift they are. Off, the wait is shortened wherever the machine is seen
    moving by itself."""
    skill = with_overrides(novice(2), reliance=0.9, patience=2.0, max_corrections=5)
    assert skill.keep_own_goal and skill.max_reliance_drift < 1.0
    assert not skill.wait_within_drift
    assert _led_stall_corrections(skill, revised=True, way=1.0) == 1
    on = with_overrides(skill, wait_within_drift=True)
    assert _led_stall_corrections(on, revised=True, way=1.0) == 0
    assert _led_stall_corrections(on, revised=True, way=0.1) == 1


def test_the_own_movement_starts_at_the_first_lever_revision_after_the_reaction_time():
    """After a new plan, ``motion_from`` is unset until the operator's first lever revision at
    or after the end of its reaction time; with an intermittent period ``p`` that comes less
    than ``p`` (plus one step) after the reaction time."""
    skill = with_overrides(novice(2), intermittent_period=0.3)
    op = HumanOperator(skill, dt=DT, max_cycles=1)
    st = op.initial_state(1)
    view = FlatTerrain(-0.02)
    q = Q_HOME.copy()
    for _ in range(3):
        op.step(st, q, np.zeros(4), view)
    t = st.time_origin + st.step * DT
    op._plan(st, t)
    assert st.motion_from == np.inf
    while st.time_origin + st.step * DT < st.react_until:
        op.step(st, q, np.zeros(4), view)
        assert st.motion_from == np.inf
    for _ in range(int(0.3 / DT) + 2):
        op.step(st, q, np.zeros(4), view)
    assert st.react_until <= st.motion_from < st.react_until + 0.3 + DT + 1e-9


def _short_stall(skill):
    """The patience rule, corrections spent, on a pose that covered 30 % of a 1 rad swing (0.7
    rad from the operator's own goal, beyond ``max_reliance_drift``) while the machine is seen
    moving by itself. Returns (phase before, phase after, the last phase record or None)."""
    op, st, view, q0 = _in_a_phase(skill)
    st.target = st.own_target = q0 + np.array([1.0, 0.0, 0.0, 0.0])
    st.initial_distance = op._distance(st, tuple(q0.tolist()))
    q_seen = tuple((q0 + np.array([0.3, 0.0, 0.0, 0.0])).tolist())
    st.best_distance = op._distance(st, q_seen)
    t = st.phase_start + 20.0
    st.last_progress = st.motion_from = st.phase_start
    st.react_until = 0.0
    st.corrections = skill.max_corrections
    st.machine_moved_at = t - DT
    phase = st.phase
    op._check_progress(st, t, q_seen, view, None)
    return phase, st.phase, (st.phase_log[-1] if st.phase_log else None)


def test_the_stall_rule_needs_the_operators_own_accept_fraction():
    """With ``stall_full_fraction`` (the default) a pose the machine, seen moving by itself,
    stalled at 30 % of the way is not accepted by the stall rule of an operator whose accept
    fraction is 0.5, although reliance 0.9 lowers the fraction of its reliance rule to 0.05
    (which refuses the pose: it is beyond ``max_reliance_drift`` of the own goal). Off, the
    stall rule uses the lowered fraction and accepts the pose."""
    skill = with_overrides(
        novice(2), reliance=0.9, accept_fraction=0.5, max_reliance_drift=0.1, keep_own_goal=True
    )
    before, after, rec = _short_stall(skill)
    assert after == before and rec is None
    off = with_overrides(skill, stall_full_fraction=False)
    before, after, rec = _short_stall(off)
    assert after == before + 1 and (rec.outcome, rec.reason) == ("accepted", "stall")
