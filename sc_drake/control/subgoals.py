"""The subgoal set consumed by the shared controller (an immutable value, validated).

The identification module produces a ``SubgoalModel`` with attributes ``subgoals (K, 4)``,
``transition (K, K)`` and optionally ``covariances (K, 4, 4)``; this module does not import it.
:meth:`SubgoalSet.from_any` accepts a :class:`SubgoalSet`, any object with those attributes, or
the arrays themselves. A :class:`SubgoalSet` is never modified in place: the adjuster (eq. 18)
returns a new one with :meth:`SubgoalSet.moved`, so a value passed through a Drake abstract
port cannot change behind its reader's back.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sc_drake.machine.conventions import JOINT_NAMES, NUM_JOINTS

#: Tolerance on the row sums of the transition matrix.
ROW_SUM_TOLERANCE = 1e-6


class ImmutableValue:
    """Base of the controller's immutable values (states and subgoal sets passed through Drake
    abstract ports): a copy, shallow or deep, is the object itself, since Drake clones abstract
    values often and nothing can change them."""

    __slots__ = ()

    def __deepcopy__(self, memo: dict) -> ImmutableValue:
        return self

    def __copy__(self) -> ImmutableValue:
        return self


@dataclass(frozen=True, eq=False)
class SubgoalSet(ImmutableValue):
    """K subgoals in joint space with their transition probabilities.

    Attributes:
        subgoals: shape (K, 4), rad, joint order (swing, boom, stick, bucket); K ≥ 1.
        transition: shape (K, K), row-stochastic; ``transition[i, j]`` is the probability that
            subgoal j follows subgoal i.
        covariances: optional shape (K, 4, 4), rad², symmetric (kept for other predictors).
    """

    subgoals: np.ndarray
    transition: np.ndarray
    covariances: np.ndarray | None = None

    def __post_init__(self) -> None:
        g = np.array(self.subgoals, dtype=float)
        if g.ndim != 2 or g.shape[1] != NUM_JOINTS:
            raise ValueError(
                f"subgoals must have shape (K, {NUM_JOINTS}) with columns {JOINT_NAMES}, "
                f"got {g.shape}"
            )
        k = g.shape[0]
        if k == 0:
            raise ValueError("subgoals is empty: need at least one subgoal")
        if not np.all(np.isfinite(g)):
            raise ValueError("subgoals must be finite (no NaN/inf)")
        t = np.array(self.transition, dtype=float)
        if t.shape != (k, k):
            raise ValueError(
                f"transition must have shape ({k}, {k}) for {k} subgoals, got {t.shape}"
            )
        if not np.all(np.isfinite(t)) or np.any(t < 0):
            raise ValueError("transition must be finite and non-negative")
        sums = t.sum(axis=1)
        if np.any(np.abs(sums - 1.0) > ROW_SUM_TOLERANCE):
            raise ValueError(
                f"transition must be row-stochastic (rows sum to 1), got row sums {sums.tolist()}"
            )
        cov = None
        if self.covariances is not None:
            cov = np.array(self.covariances, dtype=float)
            if cov.shape != (k, NUM_JOINTS, NUM_JOINTS):
                raise ValueError(
                    f"covariances must have shape ({k}, {NUM_JOINTS}, {NUM_JOINTS}), "
                    f"got {cov.shape}"
                )
            if not np.all(np.isfinite(cov)):
                raise ValueError("covariances must be finite")
            if not np.allclose(cov, np.swapaxes(cov, 1, 2), atol=1e-12, rtol=1e-9):
                raise ValueError("covariances must be symmetric")
            cov.setflags(write=False)
        g.setflags(write=False)
        t.setflags(write=False)
        object.__setattr__(self, "subgoals", g)
        object.__setattr__(self, "transition", t)
        object.__setattr__(self, "covariances", cov)

    @property
    def num_subgoals(self) -> int:
        """K, the number of subgoals."""
        return int(self.subgoals.shape[0])

    @classmethod
    def from_any(cls, model, transition=None, covariances=None) -> SubgoalSet:
        """Build from a SubgoalSet, an object with ``.subgoals``/``.transition``, or arrays.

        Args:
            model: a :class:`SubgoalSet` (returned as is), an object with attributes
                ``subgoals`` and ``transition`` (and optionally ``covariances``), or the
                subgoal array (K, 4) itself, in which case ``transition`` is required.
            transition: (K, K) when ``model`` is an array.
            covariances: optional (K, 4, 4) when ``model`` is an array.
        """
        if isinstance(model, SubgoalSet):
            return model
        if hasattr(model, "subgoals") and hasattr(model, "transition"):
            return cls(
                np.asarray(model.subgoals),
                np.asarray(model.transition),
                getattr(model, "covariances", None),
            )
        if transition is None:
            raise ValueError(
                "transition is required when subgoals are given as an array (or pass an object "
                "with .subgoals and .transition)"
            )
        return cls(np.asarray(model), np.asarray(transition), covariances)

    def moved(self, index: int, position: np.ndarray) -> SubgoalSet:
        """A new set with subgoal ``index`` at ``position`` (rad, (4,)); the rest unchanged."""
        k = self.num_subgoals
        if not 0 <= index < k:
            raise ValueError(f"subgoal index must be in [0, {k}), got {index}")
        p = np.asarray(position, dtype=float)
        if p.shape != (NUM_JOINTS,) or not np.all(np.isfinite(p)):
            raise ValueError(f"position must be a finite ({NUM_JOINTS},) vector, got {p!r}")
        g = self.subgoals.copy()
        g[index] = p
        new = object.__new__(SubgoalSet)
        g.setflags(write=False)
        object.__setattr__(new, "subgoals", g)
        object.__setattr__(new, "transition", self.transition)
        object.__setattr__(new, "covariances", self.covariances)
        return new

    def __repr__(self) -> str:
        return f"SubgoalSet(K={self.num_subgoals})"
