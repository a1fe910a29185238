"""The benchmark's result row: one episode of one run, validated once, on construction.

One :class:`EpisodeRow` per method, seed, house, phase and episode. A *run* is the rows
that share ``method``, ``seed``, ``house`` and ``phase``; within a run ``episode``
counts from 0 and ``behavior_steps`` is cumulative from the run's start, so a run's
rows are its learning curve. Agents report episodes as
:class:`~wrra.relational.records.EpisodeRecord` values (the one per-episode record
type of the library); :func:`rows_from_records` adds the run's context.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from wrra.bench.metrics import spl as spl_of
from wrra.errors import WrraError
from wrra.relational.records import EpisodeRecord

__all__ = [
    "COLUMNS",
    "FLOAT_COLUMNS",
    "INT_COLUMNS",
    "PHASES",
    "EpisodeRow",
    "ResultsFormatError",
    "rows_from_records",
]

PHASES: tuple[str, ...] = ("source", "target")


class ResultsFormatError(WrraError, ValueError):
    """A result row or file is malformed; the message names the file, line and column."""


@dataclass(frozen=True)
class EpisodeRow:
    """One episode of one method on one house with one seed.

    Attributes:
        method: the method's name, e.g. ``"two-level-transfer"``.
        seed: the seed of the run.
        house: the name of the house layout.
        episode: the episode's index within its run, from 0.
        success: whether the robot reached a room of the target class (ground truth).
        behaviors: behaviors (environment steps) taken in this episode.
        ticks: physics ticks simulated in this episode.
        path_length: metres the robot travelled.
        oracle_length: the oracle's shortest path in metres (ℓ of SPL).
        spl: success weighted by path length, see :func:`wrra.bench.metrics.spl`.
        return_: the episode's undiscounted return (column ``"return"``).
        behavior_steps: behaviors of this run up to and including this episode.
        phase: ``"source"`` (training on source houses) or ``"target"``.
        wall_time: seconds of wall-clock time the episode took.

    Raises:
        ResultsFormatError: a value of the wrong type or out of range; the message
            starts with ``column 'name'``.
    """

    method: str
    seed: int
    house: str
    episode: int
    success: bool
    behaviors: int
    ticks: int
    path_length: float
    oracle_length: float
    spl: float
    return_: float
    behavior_steps: int
    phase: str
    wall_time: float

    def __post_init__(self) -> None:
        for f in fields(self):
            _check(_column(f.name), getattr(self, f.name))

    def to_dict(self) -> dict[str, Any]:
        """The row keyed by column name (``return_`` becomes ``"return"``), plain Python
        values (numpy scalars converted)."""
        return {_column(f.name): _plain(getattr(self, f.name)) for f in fields(self)}

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> EpisodeRow:
        """Build a row from a mapping keyed by column name; exactly :data:`COLUMNS`."""
        check_columns(values)
        return cls(**{_field(c): values[c] for c in COLUMNS})


def _column(field_name: str) -> str:
    return "return" if field_name == "return_" else field_name


def _field(column: str) -> str:
    return "return_" if column == "return" else column


def _plain(value: Any) -> Any:
    return value.item() if isinstance(value, np.generic) else value


COLUMNS: tuple[str, ...] = tuple(_column(f.name) for f in fields(EpisodeRow))
STR_COLUMNS = frozenset({"method", "house", "phase"})
INT_COLUMNS = frozenset({"seed", "episode", "behaviors", "ticks", "behavior_steps"})
FLOAT_COLUMNS = frozenset({"path_length", "oracle_length", "spl", "return", "wall_time"})
_NON_NEGATIVE = frozenset(
    {"episode", "behaviors", "ticks", "behavior_steps", "path_length", "oracle_length"}
    | {"wall_time"}
)


def _check(column: str, value: Any) -> None:
    """Raise ResultsFormatError if ``value`` is not valid for ``column``."""
    if column in STR_COLUMNS:
        if not isinstance(value, str) or not value:
            raise ResultsFormatError(
                f"column {column!r}: expected a non-empty string, got {value!r}"
            )
        if column == "phase" and value not in PHASES:
            raise ResultsFormatError(
                f"column 'phase': expected one of {', '.join(PHASES)}, got {value!r}"
            )
    elif column == "success":
        if not isinstance(value, bool | np.bool_):
            raise ResultsFormatError(f"column 'success': expected a bool, got {value!r}")
    elif column in INT_COLUMNS:
        if isinstance(value, bool | np.bool_) or not isinstance(value, int | np.integer):
            raise ResultsFormatError(f"column {column!r}: expected an integer, got {value!r}")
    elif isinstance(value, bool | np.bool_) or not isinstance(value, int | float | np.number):
        raise ResultsFormatError(f"column {column!r}: expected a number, got {value!r}")
    elif not math.isfinite(value):
        raise ResultsFormatError(f"column {column!r}: expected a finite number, got {value!r}")
    if column in _NON_NEGATIVE and value < 0:
        raise ResultsFormatError(f"column {column!r}: expected a value >= 0, got {value!r}")
    if column == "spl" and not 0.0 <= value <= 1.0:
        raise ResultsFormatError(f"column 'spl': expected a value in [0, 1], got {value!r}")


def check_columns(columns: Iterable[str]) -> None:
    """Raise ResultsFormatError naming the missing and unknown columns, if any."""
    columns = list(columns)
    missing = [c for c in COLUMNS if c not in columns]
    extra = [c for c in columns if c not in COLUMNS]
    if missing or extra:
        parts = []
        if missing:
            parts.append(f"missing column(s) {', '.join(missing)}")
        if extra:
            parts.append(f"unknown column(s) {', '.join(extra)}")
        raise ResultsFormatError("; ".join(parts))


def rows_from_records(
    records: Iterable[EpisodeRecord],
    *,
    method: str,
    seed: int,
    house: str,
    phase: str,
    oracle_length: float,
    seconds: float = 0.0,
) -> list[EpisodeRow]:
    """The rows of one run from its agent's episode records, in order.

    ``episode`` counts from 0 within the run and ``behavior_steps`` accumulates the
    records' behaviors; ``seconds`` (the run's wall time) is spread evenly over its
    episodes. With ``oracle_length`` 0 (source houses, where no single ℓ exists) SPL
    is 1 for a success that did not move and 0 otherwise, as :func:`spl` defines.
    """
    records = list(records)
    per_episode = seconds / max(1, len(records))
    rows = []
    steps = 0
    for i, r in enumerate(records):
        steps += int(r.behaviors)
        rows.append(
            EpisodeRow(
                method=method,
                seed=seed,
                house=house,
                episode=i,
                success=bool(r.success),
                behaviors=int(r.behaviors),
                ticks=int(r.ticks),
                path_length=float(r.path_length),
                oracle_length=float(oracle_length),
                spl=spl_of(bool(r.success), float(r.path_length), float(oracle_length)),
                return_=float(r.episode_return),
                behavior_steps=steps,
                phase=phase,
                wall_time=per_episode,
            )
        )
    return rows
