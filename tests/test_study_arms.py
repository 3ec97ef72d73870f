"""Study arms, completion counts, per-cycle diagnostics and resuming an interrupted study."""

import dataclasses
import json
from types import SimpleNamespace

import numpy as np
import pytest

from sc_drake.cli.common import CliError
from sc_drake.cli.study import _parse_arms, arms_help
from sc_drake.control.presets import PAPER, TUNED
from sc_drake.machine.conventions import DEFAULT_POPULATION, POPULATION_NAMES
from sc_drake.machine.kinematics import forward_kinematics
from sc_drake.operators.params import NOVICE_POPULATION
from sc_drake.sim.scenario import MODES, Scenario, SharedControlConfig, load_scenario
from sc_drake.study.diagnostics import (
    cycle_diagnostics,
    cycle_fates,
    monitor_cycle_index,
    monitor_episodes,
    phase_subgoals,
)
from sc_drake.study.protocol import (
    ABLATION_ARMS,
    ARM_GROUPS,
    ARM_REGISTRY,
    ARMS,
    ORACLE_ARMS,
    READING_ARMS,
    STAGES,
    Arm,
    StudyConfig,
    Variant,
    arm_registry,
    arm_scenario,
    arm_shared,
    group_arms,
    study_controller,
    with_subgoal_rule,
)
from sc_drake.study.runner import load_config, operator_path, run_study
from sc_drake.study.settings import StudySettings
from sc_drake.study.stats import (
    COMPLETION_COLUMNS,
    completion,
    format_table,
    group_values,
    summarize,
    write_completion_csv,
)


def test_arm_parameters():
    """Ablation arms change exactly one thing against the study preset."""
    base = SharedControlConfig(preset="paper")
    assert arm_shared("manual", base) is None
    assert arm_shared("bsc", base) is base and arm_shared("bsc_sa", base) is base
    assert base.to_params() is PAPER
    no_swai = arm_shared("bsc_sa_no_swai", base).to_params()
    assert no_swai.adjust.beta == 0.0 and no_swai.blend == PAPER.blend
    assert no_swai.name == "paper_no_swai"
    dev = arm_shared("bsc_sa_deviation", base).to_params()
    assert dev.adjust.swai_mode == "deviation" and dev.adjust.beta == PAPER.adjust.beta
    for arm in ("bsc_tuned", "bsc_sa_tuned"):
        assert arm_shared(arm, base).to_params() is TUNED
    with pytest.raises(ValueError, match="arm must be one of"):
        arm_shared("bsc_fast", base)
    for arm in ("bsc_oracle", "bsc_sa_oracle"):
        oracle = arm_shared(arm, base)
        assert oracle.intent_source == "oracle" and oracle.to_params().intent == PAPER.intent
        assert oracle.to_params().blend == PAPER.blend and oracle.label == "paper_oracle"
        assert ARMS[arm][0] == arm.removesuffix("_oracle")
    assert base.intent_source == "predicted"
    with pytest.raises(ValueError, match="intent_source"):
        SharedControlConfig(intent_source="perfect")


def test_arm_scenario_sets_mode_and_controller_only():
    """An arm's trials run the study's scenario with the arm's mode and shared controller."""
    study = Scenario(name="s", control_period=0.01)
    sc = arm_scenario("bsc_sa_no_swai", study)
    assert sc.mode == "bsc_sa" and sc.control_period == 0.01 and sc.plant == study.plant
    assert sc.shared_control.adjust == {"beta": 0.0}
    assert arm_scenario("manual", study).shared_control == study.shared_control


def test_config_keeps_its_settings_and_scenario_apart():
    """The resolved study keeps its settings beside its scenario (which holds none of them);
    from_settings gives the same study back, and the two documents' YAML round trip too; the
    configuration itself is left as it was given."""
    settings = StudySettings(
        n_operators=3,
        seed=9,
        arms=("manual", "bsc_tuned"),
        demo_trench="reset",
        population="hand",
        record=False,
    )
    config = StudyConfig(settings)
    assert config.settings is settings and config.scenario == Scenario()  # not rewritten
    assert config.population is None
    study = config.resolved()
    assert study.resolved() is study
    s = study.settings
    assert (s.n_operators, s.seed, s.arms, s.demo_trench) == (
        3,
        9,
        ("manual", "bsc_tuned"),
        "reset",
    )
    assert s.population == "hand" and s.record  # record_operator 0 records
    assert study.scenario == Scenario() and not hasattr(study.scenario, "study")
    assert study.population == NOVICE_POPULATION and study.population_source == "hand"
    assert StudyConfig.from_settings(s, study.scenario).resolved() == study
    from sc_drake.study.settings import StudyDocument, dump_study, load_study

    again = load_study(data=dump_study(StudyDocument(study.scenario, s)))
    assert StudyConfig.from_settings(again.study, again.scenario).resolved() == study
    assert study.shared is PAPER and study.describe()["shared"]["name"] == "paper"


def test_the_default_population_is_stated_once():
    """StudyConfig(), StudySettings(), the study document's YAML and sc-drake study (through
    the document) share one default population, the calibrated one."""
    from sc_drake.study.settings import StudyDocument, load_study

    assert DEFAULT_POPULATION == "calibrated" and DEFAULT_POPULATION in POPULATION_NAMES
    assert StudySettings().population == DEFAULT_POPULATION
    assert StudyConfig().settings.population == DEFAULT_POPULATION
    assert load_study(data="scenario: ''").study.population == DEFAULT_POPULATION
    assert StudyDocument().study == StudyConfig().settings


def test_a_resolved_study_refuses_values_that_disagree():
    """A ResolvedStudy whose record flag or identification disagrees with its settings is a
    ValueError."""
    study = StudyConfig(StudySettings(n_operators=2, population="hand")).resolved()
    with pytest.raises(ValueError, match="settings.record"):
        dataclasses.replace(study, record_operator=None)
    with pytest.raises(ValueError, match="subgoal rule"):
        dataclasses.replace(study, identification=with_subgoal_rule(study.identification, "paper"))


@pytest.mark.parametrize(
    "settings, record, match",
    [
        ({"arms": ("manual", "nope")}, 0, "unknown arm"),
        ({"arms": ("bsc", "bsc")}, 0, "repeat"),
        ({"arms": ()}, 0, "at least one"),
        ({"demo_trench": "flat"}, 0, "demo_trench"),
        ({"n_operators": 2}, 5, "record_operator"),
        ({"n_operators": 2.0}, 0, "n_operators"),
    ],
)
def test_config_rejects_bad_values(settings, record, match):
    """Bad arms, demonstration trench, operator count or recorded operator are ValueErrors
    naming the field."""
    with pytest.raises(ValueError, match=match):
        StudyConfig(StudySettings(population="hand", **settings), record_operator=record)


def _fates(outcomes, unscored=(), phase="insert"):
    """One fate dict per cycle: a timeout in ``phase``, ``unscored`` cycle indices without a
    truck swing, the others scored."""
    out = []
    for i, o in enumerate(outcomes):
        if o == "timeout":
            fate, reason = "timeout", phase
        elif i in unscored:
            fate, reason = "unscored", "no_truck_swing"
        else:
            fate, reason = "scored", ""
        out.append({"cycle": i, "fate": fate, "reason": reason, "accepted": {"held": 1}})
    return out


def test_completion_counts_and_flags_a_group_that_lost_operators():
    """Operator 2 timed out in cycle 5 (insert): group 4-6 has 2/3 completed, 1 timeout, and
    the table says what became of each of its 9 cycles."""
    ok = (["completed"] * 6, [10.0] * 6, [0.1] * 6)
    lost = (["completed"] * 4 + ["timeout", "completed"], [10.0] * 6, [0.1] * 6)
    per_op = [{"bsc": (o[1], o[2], o[0], _fates(o[0]))} for o in (ok, ok, lost)]
    comp = {(c.stage, c.cycles): c for c in completion(per_op, {"bsc": 6})}
    assert (comp["bsc", "1-3"].completed, comp["bsc", "1-3"].timeouts) == (3, 0)
    assert not comp["bsc", "1-3"].lost
    c = comp["bsc", "4-6"]
    assert (c.completed, c.scored, c.timeouts, c.operators) == (2, 3, 1, 3) and c.lost
    assert (c.cycles_scored, c.cycles_unscored, c.timeout_phases) == (8, 0, "insert:1")
    assert c.accepted == "held:9"
    rows = summarize([{"bsc": (o[1], o[2])} for o in (ok, ok, lost)], {"bsc": 6})
    text = format_table(rows, completion=list(comp.values()))
    flagged = [line for line in text.splitlines() if "LOST" in line]
    assert len(flagged) == 1 and "4-6" in flagged[0]
    assert "2/3 completed; cycles: 8 scored, 1 timed out (insert:1)" in flagged[0]


def test_completion_gives_the_monitors_reason_for_an_unscored_cycle(tmp_path):
    """A completed cycle the monitor did not count is reported with its reason, in the table
    and in completion.csv."""
    outcomes = ["completed"] * 3
    per_op = [{"bsc": ([10.0] * 2, [0.1] * 2, outcomes, _fates(outcomes, unscored=(1,)))}]
    (c,) = completion(per_op, {"bsc": 3})
    assert (c.cycles_scored, c.cycles_unscored, c.unscored_reasons) == (2, 1, "no_truck_swing:1")
    assert c.why() == "2 scored, 1 unscored (no_truck_swing:1)"
    path = write_completion_csv([c], tmp_path / "completion.csv")
    header, row = path.read_text().splitlines()
    assert header.split(",") == list(COMPLETION_COLUMNS)
    assert row.split(",")[6:9] == ["2", "1", "no_truck_swing:1"]


def test_a_cycle_the_monitor_counted_into_the_next_is_lost_in_its_own_group():
    """Six completed operator cycles, the second never scored (the monitor counted it into the
    third): the monitor has 5 cycle times, so in its order the loss would fall in 4-6; judged
    on the operator's own cycles it falls in 1-3, and 4-6 is complete."""
    outcomes = ["completed"] * 6
    per_op = [{"bsc": ([10.0] * 5, [0.1] * 5, outcomes, _fates(outcomes, unscored=(1,)))}]
    comp = {(c.stage, c.cycles): c for c in completion(per_op, {"bsc": 6})}
    assert comp["bsc", "1-3"].completed == 0 and comp["bsc", "1-3"].cycles_unscored == 1
    assert comp["bsc", "4-6"].completed == 1
    assert comp["bsc", "4-6"].scored == 0  # the results rows still follow the monitor


def test_a_timed_out_cycle_leaves_its_own_group_incomplete_not_the_next():
    """Nine cycles, the fourth abandoned (no monitor cycle): 8 scored cycles. In the monitor's
    order cycle 7 would stand in for cycle 4 and group 7-9 would lack one; placed by the
    operator cycle each began in, 4-6 is incomplete and 7-9 holds cycles 7, 8 and 9."""
    times = [10.0, 11.0, 12.0, 14.0, 15.0, 16.0, 17.0, 18.0]  # cycles 1-3, 5-9
    dirt = [0.1, 0.2, 0.3, 0.5, 0.6, 0.7, 0.8, 0.9]
    index = [0, 1, 2, 4, 5, 6, 7, 8]
    assert group_values(times, dirt, "1-3", index) == pytest.approx((11.0, 0.6))
    assert group_values(times, dirt, "4-6", index) is None
    assert group_values(times, dirt, "7-9", index) == pytest.approx((17.0, 2.4))
    # without the index (results of earlier versions) the n-th scored cycle is cycle n
    assert group_values(times, dirt, "4-6") == pytest.approx((15.0, 1.8))
    assert group_values(times, dirt, "7-9") is None
    # a cycle the monitor counted twice is not a complete group either
    assert group_values([1.0, 2.0, 3.0], [0.1] * 3, "1-3", [0, 0, 2]) is None
    rows = summarize([{"bsc": (times, dirt, index)}], {"bsc": 9})
    assert [(r.cycles, r.n) for r in rows if r.metric == "cycle_time_s"] == [("1-3", 1), ("7-9", 1)]


def test_cycle_fates_follow_the_monitor_rule():
    """Four operator cycles (10 s each): the first swings out at 2 s and back at 6 s (scored);
    the second stops short of the truck side (no_truck_swing); the third swings out at 22 s
    and is carried back over the trench only at 31 s, in the fourth cycle, which still counts
    (scored); the fourth swings out again at 35 s and times out over the truck in the dump."""
    t = np.arange(0.0, 40.0, 0.5)
    swing = np.zeros_like(t)
    swing[(t >= 2) & (t < 6)] = 1.5
    swing[(t >= 12) & (t < 16)] = 0.7
    swing[(t >= 22) & (t < 31)] = 1.5
    swing[t >= 35] = 1.5
    dump = SimpleNamespace(phase="dump", outcome="timeout", reason="")
    acc = SimpleNamespace(phase="lift", outcome="accepted", reason="held")
    recs = [
        SimpleNamespace(index=0, start_time=0.0, end_time=9.9, outcome="completed", phases=[acc]),
        SimpleNamespace(index=1, start_time=10.0, end_time=19.9, outcome="completed", phases=[]),
        SimpleNamespace(index=2, start_time=20.0, end_time=29.9, outcome="completed", phases=[]),
        SimpleNamespace(index=3, start_time=30.0, end_time=39.9, outcome="timeout", phases=[dump]),
    ]
    assert monitor_episodes(t, swing, 1.0, 0.35) == [
        (2.0, 6.0),
        (22.0, 31.0),
        (35.0, float("inf")),
    ]
    # the monitor's two cycles began in operator cycles 0 and 2 (the third never ended)
    assert monitor_cycle_index(t, swing, recs, 1.0, 0.35) == [0, 2]
    fates = cycle_fates(t, swing, recs, truck_swing=1.0, return_swing=0.35)
    assert [(f.fate, f.reason) for f in fates] == [
        ("scored", ""),
        ("unscored", "no_truck_swing"),
        ("scored", ""),
        ("timeout", "dump"),
    ]
    assert fates[0].accepted == {"held": 1} and fates[1].max_swing == pytest.approx(0.7)
    # a completed cycle whose arm never comes back over the trench: no_return_swing
    recs[3] = SimpleNamespace(
        index=3, start_time=30.0, end_time=39.9, outcome="completed", phases=[]
    )
    assert cycle_fates(t, swing, recs, 1.0, 0.35)[3].reason == "no_return_swing"


def test_a_group_no_operator_scored_is_still_printed():
    """Both operators time out before cycle 3 of bsc_sa: the group has no results rows, and
    the table says that nobody scored it, with its timeouts."""
    ok = (["completed"] * 3, [10.0] * 3, [0.1] * 3)
    short = (["timeout", "timeout"], [10.0] * 2, [0.0] * 2)
    per_op = [
        {
            "bsc": (ok[1], ok[2], ok[0], _fates(ok[0])),
            "bsc_sa": (o[1], o[2], o[0], _fates(o[0], phase="position")),
        }
        for o in (short, short)
    ]
    comp = completion(per_op, {"bsc": 3, "bsc_sa": 3})
    rows = summarize([{k: v[:2] for k, v in op.items()} for op in per_op], {"bsc": 3, "bsc_sa": 3})
    assert {(r.stage, r.cycles) for r in rows} == {("bsc", "1-3")}
    lines = [line for line in format_table(rows, completion=comp).splitlines() if "bsc_sa" in line]
    assert len(lines) == 1 and "no operator scored" in lines[0]
    assert "0/2 completed; cycles: 0 scored, 4 timed out (position:4)" in lines[0]


def _record(index, targets, phases):
    return SimpleNamespace(index=index, targets=targets, outcome="completed", phases=phases)


def test_phase_subgoals_pick_the_nearest_to_the_demonstrated_targets():
    """The insertion subgoal is the one nearest the skilled operator's mean insertion target."""
    sg = np.array([[0.0, 0.5, 1.0, 0.5], [0.0, 0.2, 1.6, 1.2], [1.0, 0.8, 1.0, 0.2]])
    recs = [
        _record(0, {"insert": np.array([0.0, 0.21, 1.58, 1.19])}, ()),
        _record(1, {"insert": np.array([0.0, 0.19, 1.62, 1.21]), "dump": sg[2] + 0.01}, ()),
    ]
    assert phase_subgoals(recs, sg) == {"insert": 1, "dump": 2}


def test_cycle_diagnostics_by_hand():
    """Depths of a two-cycle log: lowest edge while digging, mean p* digging, subgoal edges."""
    qa = np.array([0.0, 0.3, 1.5, 1.0])
    qb = np.array([0.0, 0.1, 1.7, 1.3])  # deeper
    states = np.vstack([qa, qb, qa, qb, qa])
    x = np.hstack([states, np.zeros((5, 4))])
    phase = np.array([[0], [1], [2], [1], [4]], float)  # position, insert, scoop, insert, swing
    cyc = np.array([[0], [0], [0], [1], [1]], float)
    p = np.array([[0.1], [0.4], [0.6], [0.8], [0.9]])
    t = np.arange(5) * 0.02
    logs = {
        "state": (t, x),
        "operator_phase": (t, phase),
        "operator_cycle": (t, cyc),
        "blend_weight": (t, p),
    }
    ins = SimpleNamespace(
        phase="insert", target=SimpleNamespace(tip=np.array([0.6, 0.0, -0.03])), final_target=qb
    )
    recs = [_record(0, {}, (ins,)), _record(1, {}, ())]
    nominal = np.array([qa, qb])
    adjusted = np.array([qa, qb - [0, 0.05, 0, 0]])
    snaps = [
        SimpleNamespace(cycle=0, dig_line_z=np.array([-0.01, -0.02]), subgoals=nominal),
        SimpleNamespace(cycle=1, dig_line_z=np.array([-0.05, -0.03]), subgoals=adjusted),
    ]
    d = cycle_diagnostics(logs, recs, snaps, {"insert": 1, "scoop": 0}, nominal)
    z = lambda q: float(forward_kinematics(q).bucket_tip[2])  # noqa: E731
    assert d[0].achieved_cut_z == pytest.approx(min(z(qb), z(qa)))
    assert d[0].mean_p_dig == pytest.approx(0.5)
    assert d[1].mean_p_dig == pytest.approx(0.8)
    assert d[0].floor_insert_z == -0.02 and d[1].floor_min_z == -0.05
    assert d[0].insert_subgoal_z == pytest.approx(z(qb))
    assert d[1].insert_subgoal_z == pytest.approx(z(adjusted[1]))
    assert d[1].nominal_insert_z == pytest.approx(z(qb))
    assert d[0].intended_insert_z == -0.03 and d[0].relied_insert_z == pytest.approx(z(qb))
    assert np.isnan(d[1].intended_insert_z)


TINY = StudyConfig(
    StudySettings(
        n_operators=2,
        seed=5,
        manual_cycles=3,
        assisted_cycles=3,
        demo_cycles=2,
        arms=("bsc", "bsc_sa_no_swai"),
        population="hand",
    ),
    record_operator=None,
)


@pytest.fixture(scope="module")
def tiny_study(tmp_path_factory):
    out = tmp_path_factory.mktemp("tiny")
    return run_study(TINY, out, workers=1, progress=False), out


@pytest.mark.slow
def test_each_operator_is_kept_as_it_finishes(tiny_study):
    """OUT/operators/NNN.json per operator, with every arm and its diagnostics per cycle."""
    result, out = tiny_study
    for i in range(TINY.settings.n_operators):
        d = json.loads(operator_path(out, i).read_text())
        assert set(d["stages"]) == {"bsc", "bsc_sa_no_swai"}
        assert len(d["stages"]["bsc"]["diagnostics"]) >= 1
    assert load_config(out) == TINY.resolved() == result.config
    from sc_drake.study.settings import load_study

    document = load_study(out / "study.yaml")  # names the folder's scenario.yaml
    assert document.scenario == "scenario.yaml"
    again = StudyConfig.from_settings(document.study, document.scenario_file(out).scenario)
    assert again.resolved() == result.config
    assert load_scenario(out / "scenario.yaml") == result.config.scenario
    summary = json.loads((out / "study.json").read_text())
    assert summary["preset"] == "paper" and summary["completion"]
    assert (out / "ablation.csv").is_file()  # a non-standard arm: the ablation table
    assert (out / "diagnostics_bsc.png").is_file()


@pytest.mark.slow
def test_resume_runs_only_the_missing_operator_and_gives_the_same_tables(tiny_study, tmp_path):
    """Delete operator 1's file; --resume runs it alone, and the tables are byte-identical."""
    result, out = tiny_study
    before = {n: (out / n).read_text() for n in ("ablation.csv", "completion.csv")}
    operator_path(out, 1).unlink()
    again = run_study(StudyConfig(), out, workers=1, progress=False, resume=True)
    assert again.resumed == 1
    assert again.config == TINY.resolved()  # the stored study, not the one passed
    for name, text in before.items():
        assert (out / name).read_text() == text


def test_resume_without_a_study_is_a_clear_error(tmp_path):
    """Resuming a folder that holds no study names the missing configuration."""
    with pytest.raises(ValueError, match="no study to resume"):
        run_study(TINY, tmp_path, resume=True)


def test_every_arm_is_known():
    """The arms' modes are the closed loop's modes."""
    assert {mode for mode, _ in ARMS.values()} == {"manual", "bsc", "bsc_sa"}


def test_the_arm_lists_are_read_from_the_registry():
    """ARMS, the groups and the standard stages all come from the one registry."""
    assert list(ARMS) == list(ARM_REGISTRY)
    assert all(ARMS[name] == (arm.mode, arm.description) for name, arm in ARM_REGISTRY.items())
    assert STAGES == MODES == StudySettings().arms == group_arms("standard")
    for group, arms in (("ablation", ABLATION_ARMS), ("readings", READING_ARMS)):
        assert group_arms(group) == ("manual", *arms)
    assert group_arms("oracle") == ("manual", *ORACLE_ARMS)
    assert READING_ARMS[-1] == "bsc_sa_hold_release"  # the order the readings are run and shown
    with pytest.raises(ValueError, match="arm group must be one of"):
        group_arms("everything")
    base = SharedControlConfig(preset="paper")
    for name, arm in ARM_REGISTRY.items():
        shared = arm_shared(name, base)
        assert (shared is None) == (arm.mode == "manual"), name
        assert arm_scenario(name, Scenario()).mode == arm.mode


@pytest.mark.parametrize(
    "fields, match",
    [
        (("bsc_half", "bsc", "no rule"), "'bsc_half': the assisted mode 'bsc' needs a shared"),
        (("bsc_sa_half", "bsc_sa", "no rule", None, ("ablation",)), "'bsc_sa_half'"),
        (("manual_rule", "manual", "a rule", study_controller), "'manual_rule': the manual"),
        (("bsc_warp", "warp", "no mode", study_controller), "'bsc_warp': mode must be one of"),
        (("bsc_bare", "bsc", "", study_controller), "'bsc_bare': needs a name and a desc"),
        (("bsc_lost", "bsc", "x", study_controller, ("fast",)), "'bsc_lost': unknown groups"),
        (("bsc_2", "bsc", "x", study_controller, ("oracle", "oracle")), "'bsc_2': a group"),
    ],
)
def test_a_half_defined_arm_fails_when_it_is_defined(fields, match):
    """An arm without a shared-control rule for its assisted mode (or otherwise incomplete) is
    a ValueError naming it where it is defined, that is when the protocol is imported; it is
    never given a preset silently."""
    with pytest.raises(ValueError, match=match):
        Arm(*fields)


def test_the_registry_rejects_an_arm_defined_twice_and_an_empty_group():
    """Two entries of one name, or a group no arm belongs to, fail when the registry is built."""
    rule = Variant("x", adjust=(("beta", 0.0),))
    every = tuple(ARM_GROUPS)
    twice = (Arm("bsc_x", "bsc", "a", rule, every), Arm("bsc_x", "bsc", "b", rule, every))
    with pytest.raises(ValueError, match="'bsc_x': defined twice"):
        arm_registry(twice)
    with pytest.raises(ValueError, match="arm group 'oracle': no arm belongs to it"):
        arm_registry((Arm("bsc_x", "bsc", "a", rule, ("standard", "ablation", "readings")),))


def test_the_cli_arms_come_from_the_registry():
    """--arms takes every group and every arm of the registry, and its help lists them all."""
    for group in ARM_GROUPS:
        assert _parse_arms(group) == group_arms(group)
    assert _parse_arms("bsc_sa_blend_velocity, manual") == ("bsc_sa_blend_velocity", "manual")
    with pytest.raises(CliError, match="--arms: expected a comma-separated list of manual"):
        _parse_arms("manual,warp")
    text = arms_help()
    assert all(f"'{group}'" in text for group in ARM_GROUPS)
    assert all(name in text for name in ARM_REGISTRY)


def test_an_arm_that_cannot_run_on_the_studys_controller_is_refused_by_name():
    """The hold-release arm needs the goal filter; under the tuned preset (another predictor)
    the study is refused before any trial, with one message naming the arm and the reason."""
    scenario = dataclasses.replace(
        Scenario(name="study"), shared_control=SharedControlConfig(preset="tuned")
    )
    settings = StudySettings(n_operators=1, arms=("manual", "bsc_sa_hold_release"))
    with pytest.raises(ValueError, match="arm 'bsc_sa_hold_release' cannot run.*filter"):
        StudyConfig(settings, scenario, record_operator=None)
    ok = dataclasses.replace(settings, arms=("manual", "bsc_sa_tuned"))
    StudyConfig(ok, scenario, record_operator=None).resolved()
