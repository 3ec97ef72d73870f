"""The virtual user study of the paper's protocol (§VI-B) with simulated operators.

For each novice operator (NO), drawn from the novice population by a seed, and one skilled
operator (SO):

1. **MSt** — the NO does 3 cycles manually on a fresh trench.
2. **DSt** — the SO demonstrates 3 cycles manually on a fresh trench; the subgoals are
   identified from that log by MCV + BNPC (a separate demonstration per NO, as in the paper:
   "the identified subgoals are also slightly different since different demonstrations
   generate different data sets").
3. **BSC-St** — the NO does 9 cycles with BSC (nominal subgoals) on a fresh trench.
4. **BSC/SA-St** — the NO does 9 cycles with BSC and subgoal adjustment on a fresh trench.

Each cycle's time and the dirt it delivered to the truck are scored from observation by
:mod:`sc_drake.monitor`. Nothing is tuned per operator or per stage: one :class:`StudyConfig`
holds every parameter for the whole study.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from sc_drake.control.presets import SharedControlParams
from sc_drake.identification.identify import IdentificationParams, SubgoalIdentifier
from sc_drake.identification.logio import DemoLog
from sc_drake.identification.model import SubgoalModel
from sc_drake.operators.params import SKILLED, novice

STAGES = ("manual", "bsc", "bsc_sa")

#: Identification settings for the excavator task (used by the study and the demo):
#: eq. 9 with the joystick's full range [-1, 1] (the device range is known, so a demonstration
#: that never uses full lever travel is not stretched), the default MCV ratio gamma = 0.2 and
#: window 0.5 s, and the swing weighted 2 in eqs. 6-7 — the paper's weights exist "to
#: selectively emphasize the motion of one or more specific robot DOF, which will cause a more
#: significant change of robot configuration": the swing carries the whole arm between the
#: trench and the truck. Measured on a 3-cycle skilled demonstration: with unit weights gamma =
#: 0.2 finds no subgoal at the truck; with w_swing = 2 it finds 7 subgoals, one per phase, each
#: within 0.03-0.08 of the joint range of the operator's own phase target.
#: The transition matrix is smoothed with a = 0.1 (not 1): a 3-cycle demonstration gives each
#: row only ~3 counts, and a = 1 would spread a third of every row over unseen transitions.
TASK_IDENTIFICATION = IdentificationParams(
    gamma=0.2,
    weights=(2.0, 1.0, 1.0, 1.0),
    command_range=((-1.0,) * 4, (1.0,) * 4),
    transition_smoothing=0.1,
)


@dataclass(frozen=True)
class StudyConfig:
    """Every parameter of a study, fixed once (listed in the study's output).

    Attributes:
        n_operators: number of novice operators.
        seed: master seed; operator and demonstration seeds are drawn from it.
        manual_cycles, assisted_cycles, demo_cycles: cycles per stage (3, 9, 3 in the paper).
        shared: shared-control parameters (intent, DSC/OEM blending, AEHR/HSTF/SWAI).
        identification: MCV + BNPC parameters.
        record_operator: index of the operator whose BSC/SA stage is recorded in Meshcat
            (None: no recording).
    """

    n_operators: int = 10
    seed: int = 2024
    manual_cycles: int = 3
    assisted_cycles: int = 9
    demo_cycles: int = 3
    shared: SharedControlParams = field(default_factory=SharedControlParams)
    identification: IdentificationParams = TASK_IDENTIFICATION
    record_operator: int | None = 0

    def __post_init__(self) -> None:
        if self.n_operators < 1:
            raise ValueError(f"n_operators must be >= 1, got {self.n_operators}")
        for name in ("manual_cycles", "assisted_cycles", "demo_cycles"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be >= 1")

    def seeds(self) -> list[tuple[int, int, int]]:
        """(novice population seed, novice behaviour seed, skilled demo seed) per operator."""
        rng = np.random.default_rng(self.seed)
        draws = rng.integers(0, 2**31 - 1, size=(self.n_operators, 3))
        return [tuple(int(v) for v in row) for row in draws]

    def describe(self) -> dict:
        """A JSON-able listing of the parameters."""

        def clean(v):
            if isinstance(v, dict):
                return {k: clean(x) for k, x in v.items()}
            if isinstance(v, (list, tuple)):
                return [clean(x) for x in v]
            if isinstance(v, (np.floating, np.integer)):
                return v.item()
            if isinstance(v, np.ndarray):
                return v.tolist()
            return v

        return clean(asdict(self))


@dataclass
class StageResult:
    """Cycle times (s) and dirt per cycle (kg) of one stage, in cycle order."""

    stage: str
    cycle_times: list[float]
    dirt_kg: list[float]
    outcomes: list[str]


@dataclass
class OperatorResult:
    """Everything one operator's session produced (picklable, for Dask)."""

    index: int
    operator: str
    seeds: tuple[int, int, int]
    stages: dict[str, StageResult]
    subgoals: np.ndarray
    subgoals_adjusted: np.ndarray
    heights_initial: np.ndarray
    heights_after_bsc_sa: np.ndarray
    n_subgoals: int
    recording_html: str | None = None
    sim_time: float = 0.0
    wall_time: float = 0.0


def identify_from_trial(trial, params: IdentificationParams) -> SubgoalModel:
    """Identify subgoals (MCV + BNPC) from a demonstration trial's logs."""
    from sc_drake.conventions import COMMAND_COLUMNS, POSITION_COLUMNS

    t, u = trial.logs["operator_command"]
    _, x = trial.logs["state"]
    log = DemoLog(
        t=t,
        commands=u,
        states=x[:, :4],
        command_names=COMMAND_COLUMNS,
        state_names=POSITION_COLUMNS,
    )
    return SubgoalIdentifier(params).fit(log)


def _stage(trial, stage: str) -> StageResult:
    return StageResult(
        stage=stage,
        cycle_times=[c.cycle_time for c in trial.cycles],
        dirt_kg=[c.dirt_kg for c in trial.cycles],
        outcomes=[r.outcome for r in trial.operator_cycles],
    )


def run_operator(index: int, config: StudyConfig) -> OperatorResult:
    """One novice operator's whole session (MSt, DSt, BSC-St, BSC/SA-St); deterministic."""
    import time

    from sc_drake.runs import run_trial

    seeds = config.seeds()[index]
    pop_seed, behaviour_seed, demo_seed = seeds
    skill = novice(pop_seed)
    wall = time.perf_counter()
    manual = run_trial("manual", skill, behaviour_seed, config.manual_cycles)
    demo = run_trial("manual", SKILLED, demo_seed, config.demo_cycles)
    model = identify_from_trial(demo, config.identification)
    bsc = run_trial(
        "bsc", skill, behaviour_seed + 1, config.assisted_cycles, model, shared=config.shared
    )
    meshcat = None
    record = config.record_operator == index
    if record:
        from pydrake.geometry import Meshcat, MeshcatParams

        params = MeshcatParams()
        params.host = "localhost"
        meshcat = Meshcat(params)
    sa = run_trial(
        "bsc_sa",
        skill,
        behaviour_seed + 2,
        config.assisted_cycles,
        model,
        shared=config.shared,
        meshcat=meshcat,
        record=record,
    )
    html = meshcat.StaticHtml() if meshcat is not None else None
    trials = (manual, demo, bsc, sa)
    return OperatorResult(
        index=index,
        operator=skill.name,
        seeds=seeds,
        stages={
            "manual": _stage(manual, "manual"),
            "bsc": _stage(bsc, "bsc"),
            "bsc_sa": _stage(sa, "bsc_sa"),
        },
        subgoals=model.subgoals.copy(),
        subgoals_adjusted=sa.subgoals_final.subgoals.copy(),
        heights_initial=sa.heights_initial,
        heights_after_bsc_sa=sa.heights_final,
        n_subgoals=int(model.subgoals.shape[0]),
        recording_html=html,
        sim_time=sum(tr.sim_time for tr in trials),
        wall_time=time.perf_counter() - wall,
    )
