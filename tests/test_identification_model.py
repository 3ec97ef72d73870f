"""Tests of SubgoalModel and its exact JSON round trip (sc_drake.identification.model)."""

import json

import numpy as np
import pytest

from sc_drake.identification.model import SubgoalModel


def _model(seed: int = 0, k: int = 3, m: int = 2) -> SubgoalModel:
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(k, m, m))
    t = rng.uniform(0.01, 1.0, size=(k, k))
    w = rng.uniform(0.1, 1.0, size=k)
    sub = rng.normal(size=(k, m))
    sub[0, 0] = 0.1 + 0.2  # 0.30000000000000004
    sub[-1, -1] = 1e-300
    return SubgoalModel(
        subgoals=sub,
        covariances=a @ np.swapaxes(a, 1, 2),
        transition=t / t.sum(axis=1, keepdims=True),
        support=rng.integers(1, 100, size=k),
        weights=w / w.sum(),
        visit_sequence=tuple(int(v) for v in rng.integers(0, k, size=7)),
        state_names=tuple(f"x{i}" for i in range(m)),
        command_names=tuple(f"u{i}" for i in range(m)),
        state_range=np.array([[-1.0] * m, [2.5] * m]),
        command_range=np.array([[1000.0] * m, [2000.0] * m]),
        params={"method": "mcv", "gamma": 0.2, "weights": (1.0, 2.0), "nested": {"a": (1, 2)}},
    )


def test_json_round_trip_is_exact():
    """from_json(to_json(model)) equals the model bit for bit, arrays and params alike."""
    model = _model()
    back = SubgoalModel.from_json(model.to_json())
    assert back == model
    for name in ("subgoals", "covariances", "transition", "weights", "state_range"):
        assert getattr(back, name).tobytes() == getattr(model, name).tobytes()
    assert back.support.dtype == np.int64
    assert back.params["weights"] == [1.0, 2.0]  # tuples are stored as JSON lists
    assert SubgoalModel.from_json(back.to_json(indent=None)) == model


def test_save_and_load(tmp_path):
    """save then load returns an equal model; a modified model is not equal."""
    model = _model(1, k=4, m=3)
    path = model.save(tmp_path / "subgoals.json")
    assert SubgoalModel.load(path) == model
    other = _model(2, k=4, m=3)
    assert other != model


def test_arrays_are_read_only():
    """The model's arrays cannot be modified in place (frozen model)."""
    model = _model()
    with pytest.raises(ValueError):
        model.subgoals[0, 0] = 5.0


def test_invalid_content_is_rejected():
    """A non-stochastic transition, wrong shapes or a foreign JSON document raise ValueError."""
    model = _model()
    d = model.to_dict()
    bad = dict(d, transition=(np.asarray(d["transition"]) * 2).tolist())
    with pytest.raises(ValueError, match="row-stochastic"):
        SubgoalModel.from_dict(bad)
    with pytest.raises(ValueError, match="covariances"):
        SubgoalModel.from_dict(dict(d, covariances=d["covariances"][:2]))
    with pytest.raises(ValueError, match="visit_sequence"):
        SubgoalModel.from_dict(dict(d, visit_sequence=[0, 9]))
    with pytest.raises(ValueError, match="not a"):
        SubgoalModel.from_json(json.dumps({"format": "other"}))
    with pytest.raises(ValueError, match="invalid"):
        SubgoalModel.from_json("{not json")


def test_table_lists_every_subgoal_with_support():
    """The text table has a header and one row per subgoal, with the support counts."""
    model = _model(k=3)
    lines = model.table().splitlines()
    assert len(lines) == 4 and "support" in lines[0]
    for r, line in enumerate(lines[1:]):
        assert line.split()[:2] == [str(r), str(int(model.support[r]))]
