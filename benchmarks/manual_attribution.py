"""Which of the operator's new rules changed a study novice's manual results.

    python benchmarks/manual_attribution.py BEFORE_DIR INDEX [INDEX ...]

For each study operator ``INDEX`` of the study in ``BEFORE_DIR`` (a ``sc-drake study --out``
directory run before the rules existed), reruns its manual arm with today's operator and with
all three new rules switched off — the 0.2 s persistence of unexplained motion
(``MachineBelief.persistence = 0``), the bound on letting the machine decide
(``keep_own_goal``), and the held behaviours (``held_gain = 1``, ``accept_when_held``), which
must give back the stored results — and with each rule alone on; prints the cycle times of each
beside the stored ones, and the manual phases accepted per reason. A rule alone that changes
the stored results is one that changed them. Nothing is chosen from these figures.
"""

from __future__ import annotations

import dataclasses
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # this checkout's sc_drake

import functools  # noqa: E402

import numpy as np  # noqa: E402

import sc_drake.operators.human as human  # noqa: E402
from sc_drake.operators.belief import MachineBelief  # noqa: E402
from sc_drake.sim.runs import TrialSpec, run_trial  # noqa: E402
from sc_drake.study.protocol import arm_scenario, arm_seed  # noqa: E402
from sc_drake.study.runner import load_config  # noqa: E402

_OFF = {"belief": 0.0, "keep_own_goal": False, "held_gain": 1.0, "accept_when_held": False}
VARIANTS = {
    "today": {},
    "all three off": _OFF,
    "persistence only": {**_OFF, "belief": None},
    "keep_own_goal only": {**_OFF, "keep_own_goal": True},
    "held rules only": {**_OFF, "held_gain": 3.0, "accept_when_held": True},
}


def main() -> int:
    if len(sys.argv) < 3:
        print("usage: manual_attribution.py BEFORE_DIR INDEX [INDEX ...]", file=sys.stderr)
        return 2
    out = Path(sys.argv[1])
    config = load_config(out)
    scenario = arm_scenario("manual", config.scenario)
    for arg in sys.argv[2:]:
        i = int(arg)
        stored = json.loads((out / "operators" / f"{i:03d}.json").read_text())["stages"]["manual"]
        pop_seed, behaviour_seed, _ = config.seeds()[i]
        skill = config.population.sample(pop_seed)
        print(f"operator {i} ({skill.name}, reliance {skill.reliance:.3f}):")
        print(f"  {'stored':18s} {np.round(stored['cycle_times'], 2).tolist()}")
        for label, change in VARIANTS.items():
            change = dict(change)
            persistence = change.pop("belief", None)
            sk = dataclasses.replace(skill, **change)
            spec = TrialSpec(sk, arm_seed("manual", behaviour_seed), config.cycles_of("manual"))
            # the operator model builds its belief with the defaults: set the persistence there
            human.MachineBelief = (
                MachineBelief
                if persistence is None
                else functools.partial(MachineBelief, persistence=persistence)
            )
            r = run_trial(scenario, spec)
            human.MachineBelief = MachineBelief
            reasons: dict[str, int] = {}
            for c in r.operator_cycles:
                for p in c.phases:
                    if p.outcome == "accepted":
                        reasons[p.reason] = reasons.get(p.reason, 0) + 1
            times = np.round([c.cycle_time for c in r.cycles], 2).tolist()
            same = times == np.round(stored["cycle_times"], 2).tolist()
            print(f"  {label:18s} {times} {'= stored' if same else ''} accepted {reasons}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
