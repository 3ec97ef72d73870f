"""The identified task model: subgoals, their covariances, order and transitions (pure numpy).

A :class:`SubgoalModel` is what the identification produces and the shared-control loop loads.
It serializes to JSON exactly: floats are written with Python's shortest round-trip repr, so
``SubgoalModel.from_json(model.to_json()) == model`` holds bit for bit.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sc_drake.identification.normalize import check_range
from sc_drake.machine.checks import POSITIVE, check

FloatArray = NDArray[np.float64]
FORMAT = "sc_drake.SubgoalModel"
FORMAT_VERSION = 1


def _frozen(a: np.ndarray, dtype: type = float) -> np.ndarray:
    arr = np.array(a, dtype=dtype)
    arr.setflags(write=False)
    return arr


def _jsonable(value: Any) -> Any:
    """Plain-JSON copy of a params value (tuples -> lists, numpy scalars -> Python)."""
    return json.loads(json.dumps(value, default=_json_default, allow_nan=False))


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.floating):
        return float(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    raise TypeError(f"{type(obj).__name__} is not JSON serializable")


@dataclass(frozen=True, eq=False)
class SubgoalModel:
    """Subgoals identified from a demonstration, in temporal order of the task cycle.

    Attributes:
        subgoals: subgoal states, shape (K, m), state units (rad for joint angles), row r the
            r-th subgoal of the cycle (ordered by first visit in the demonstration).
        covariances: cluster covariances, shape (K, m, m), state units squared.
        transition: row-stochastic (K, K) matrix, ``transition[i, j]`` the probability that
            subgoal j is visited right after i; counted from the demonstration's sequence of
            visited subgoals including the wrap-around, Laplace-smoothed.
        support: number of distribution points assigned to each subgoal, shape (K,).
        weights: mixture weights of the subgoals (sum 1), shape (K,).
        visit_sequence: the demonstration's sequence of visited subgoals (indices into
            ``subgoals``), from which ``transition`` was counted.
        state_names: the m state channel names.
        command_names: the m command channel names.
        state_range: (2, m) min/max of each state over the demonstration (eq. 9 range).
        command_range: (2, m) min/max of each command (eq. 9 range).
        params: JSON-compatible dict of the parameters used (method, window, gamma, ...).
    """

    subgoals: FloatArray
    covariances: FloatArray
    transition: FloatArray
    support: NDArray[np.int64]
    weights: FloatArray
    visit_sequence: tuple[int, ...]
    state_names: tuple[str, ...]
    command_names: tuple[str, ...]
    state_range: FloatArray
    command_range: FloatArray
    params: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        g = _frozen(self.subgoals)
        if g.ndim != 2 or g.shape[0] < 1 or g.shape[1] < 1:
            raise ValueError(f"subgoals must have shape (K, m) with K, m >= 1, got {g.shape}")
        k, m = g.shape
        cov = _frozen(self.covariances)
        if cov.shape != (k, m, m):
            raise ValueError(f"covariances must have shape ({k}, {m}, {m}), got {cov.shape}")
        if not np.allclose(cov, np.swapaxes(cov, 1, 2), rtol=1e-9, atol=1e-15):
            raise ValueError("covariances must be symmetric")
        tr = _frozen(self.transition)
        if tr.shape != (k, k):
            raise ValueError(f"transition must have shape ({k}, {k}), got {tr.shape}")
        if np.any(tr < 0) or not np.allclose(tr.sum(axis=1), 1.0, rtol=0, atol=1e-9):
            raise ValueError("transition must be row-stochastic (entries >= 0, rows sum to 1)")
        sup = _frozen(self.support, np.int64)
        if sup.shape != (k,) or np.any(sup < 0):
            raise ValueError(f"support must be {k} counts >= 0, got {self.support}")
        w = _frozen(self.weights)
        if w.shape != (k,) or np.any(w < 0) or not np.isclose(w.sum(), 1.0, atol=1e-9):
            raise ValueError(f"weights must be {k} values >= 0 summing to 1")
        visits = tuple(int(v) for v in self.visit_sequence)
        if any(not 0 <= v < k for v in visits):
            raise ValueError(f"visit_sequence entries must be in 0..{k - 1}")
        sn = tuple(str(s) for s in self.state_names)
        cn = tuple(str(s) for s in self.command_names)
        if len(sn) != m or len(cn) != m:
            raise ValueError(f"need {m} state and command names, got {len(sn)} and {len(cn)}")
        for arr, name in (
            (g, "subgoals"),
            (cov, "covariances"),
            (tr, "transition"),
            (w, "weights"),
        ):
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"{name} contain NaN or infinite values")
        sr = _frozen(check_range(self.state_range, m, "state"))
        cr = _frozen(check_range(self.command_range, m, "command"))
        for attr, val in (
            ("subgoals", g),
            ("covariances", cov),
            ("transition", tr),
            ("support", sup),
            ("weights", w),
            ("visit_sequence", visits),
            ("state_names", sn),
            ("command_names", cn),
            ("state_range", sr),
            ("command_range", cr),
            ("params", _jsonable(dict(self.params))),
        ):
            object.__setattr__(self, attr, val)

    @property
    def n_subgoals(self) -> int:
        """K."""
        return int(self.subgoals.shape[0])

    @property
    def m(self) -> int:
        """State dimension."""
        return int(self.subgoals.shape[1])

    def __eq__(self, other: object) -> bool:
        """Exact equality of every field (arrays compared element by element)."""
        if not isinstance(other, SubgoalModel):
            return NotImplemented
        arrays = (
            "subgoals",
            "covariances",
            "transition",
            "support",
            "weights",
            "state_range",
            "command_range",
        )
        return (
            all(np.array_equal(getattr(self, a), getattr(other, a)) for a in arrays)
            and self.visit_sequence == other.visit_sequence
            and self.state_names == other.state_names
            and self.command_names == other.command_names
            and self.params == other.params
        )

    __hash__ = None  # type: ignore[assignment]

    def to_dict(self) -> dict[str, Any]:
        """Plain-JSON dict of the model."""
        return {
            "format": FORMAT,
            "version": FORMAT_VERSION,
            "state_names": list(self.state_names),
            "command_names": list(self.command_names),
            "subgoals": self.subgoals.tolist(),
            "covariances": self.covariances.tolist(),
            "transition": self.transition.tolist(),
            "support": self.support.tolist(),
            "weights": self.weights.tolist(),
            "visit_sequence": list(self.visit_sequence),
            "state_range": self.state_range.tolist(),
            "command_range": self.command_range.tolist(),
            "params": dict(self.params),
        }

    def to_json(self, indent: int | None = 2) -> str:
        """JSON text of the model (exact round trip through :meth:`from_json`)."""
        return json.dumps(self.to_dict(), indent=indent, allow_nan=False)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> SubgoalModel:
        """Inverse of :meth:`to_dict`; raises ValueError on a wrong format or content."""
        if d.get("format") != FORMAT:
            raise ValueError(f"not a {FORMAT} document (format = {d.get('format')!r})")
        if d.get("version") != FORMAT_VERSION:
            raise ValueError(f"unsupported {FORMAT} version {d.get('version')!r}")
        keys = (
            "subgoals",
            "covariances",
            "transition",
            "support",
            "weights",
            "visit_sequence",
            "state_names",
            "command_names",
            "state_range",
            "command_range",
            "params",
        )
        missing = [k for k in keys if k not in d]
        if missing:
            raise ValueError(f"{FORMAT} document lacks {missing}")
        return cls(**{k: d[k] for k in keys})

    @classmethod
    def from_json(cls, text: str) -> SubgoalModel:
        """Parse :meth:`to_json` output."""
        try:
            d = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ValueError(f"invalid SubgoalModel JSON: {exc}") from None
        if not isinstance(d, dict):
            raise ValueError("invalid SubgoalModel JSON: the top level must be an object")
        return cls.from_dict(d)

    def save(self, path: str | Path) -> Path:
        """Write :meth:`to_json` to ``path``."""
        p = Path(path)
        p.write_text(self.to_json() + "\n", encoding="utf-8")
        return p

    @classmethod
    def load(cls, path: str | Path) -> SubgoalModel:
        """Read a model written by :meth:`save`."""
        return cls.from_json(Path(path).read_text(encoding="utf-8"))

    def table(self) -> str:
        """Text table of the subgoals (index, support, weight, state values)."""
        head = ["#", "support", "weight", *self.state_names]
        rows = [head]
        for r in range(self.n_subgoals):
            rows.append(
                [str(r), str(int(self.support[r])), f"{self.weights[r]:.3f}"]
                + [f"{v:.4f}" for v in self.subgoals[r]]
            )
        widths = [max(len(row[c]) for row in rows) for c in range(len(head))]
        lines = ["  ".join(s.rjust(wd) for s, wd in zip(row, widths, strict=True)) for row in rows]
        return "\n".join(lines)


#: One cycle of the trench task written down by hand from the skilled operator's plan, rad
#: (swing, boom, stick, bucket): over the trench, scoop, lift, at the truck, dump, back.
HAND_CYCLE: NDArray[np.float64] = np.array(
    [
        [0.0, 0.47, 1.38, 0.37],
        [0.0, 0.33, 1.55, 1.08],
        [0.0, 0.89, 1.44, 1.46],
        [1.57, 0.73, 1.06, 1.66],
        [1.55, 0.73, 1.05, 0.41],
        [0.0, 0.80, 1.57, 0.56],
    ]
)


def cyclic_model(
    poses: NDArray[np.float64] = HAND_CYCLE,
    std: float = 0.03,
    leave: float = 0.02,
    state_names: tuple[str, ...] | None = None,
    command_names: tuple[str, ...] | None = None,
) -> SubgoalModel:
    """A subgoal model written by hand: ``poses`` visited in a cycle.

    Args:
        poses: subgoals, (K, m), in state units (rad for the excavator), K >= 2.
        std: standard deviation of every subgoal along every state, same units (> 0).
        leave: transition probability from a subgoal to each subgoal other than its successor;
            the successor gets the rest, ``1 - leave (K - 1)`` (must stay > ``leave``).
        state_names, command_names: column names (default: the excavator's
            ``q_<joint>`` / ``u_<joint>``).

    Raises:
        ValueError: for fewer than 2 poses, a non-positive ``std`` or a ``leave`` that leaves
            the successor no more likely than the others.
    """
    from sc_drake.machine.conventions import COMMAND_COLUMNS, POSITION_COLUMNS

    sg = np.asarray(poses, dtype=float)
    if sg.ndim != 2 or sg.shape[0] < 2 or not np.all(np.isfinite(sg)):
        raise ValueError(f"poses must be a finite (K >= 2, m) array, got shape {sg.shape}")
    k, m = sg.shape
    check("std", std, POSITIVE)
    if not (0 <= leave and 1.0 - leave * (k - 1) > leave):
        raise ValueError(f"leave = {leave} leaves the successor no more likely than the others")
    transition = np.full((k, k), float(leave))
    for i in range(k):
        transition[i, (i + 1) % k] = 1.0 - leave * (k - 1)
    return SubgoalModel(
        subgoals=sg,
        covariances=np.array([np.eye(m) * std**2] * k),
        transition=transition,
        support=np.full(k, 10),
        weights=np.full(k, 1.0 / k),
        visit_sequence=tuple(range(k)) * 2,
        state_names=tuple(state_names or POSITION_COLUMNS),
        command_names=tuple(command_names or COMMAND_COLUMNS),
        state_range=np.stack([sg.min(0) - 0.1, sg.max(0) + 0.1]),
        command_range=np.stack([-np.ones(m), np.ones(m)]),
        params={"method": "by hand"},
    )
