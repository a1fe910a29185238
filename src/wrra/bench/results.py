"""Benchmark result rows, their CSV and JSON files, and the per-method summary.

One :class:`EpisodeRow` per method, seed, house and episode. A *run* is the rows that
share ``method``, ``seed``, ``house`` and ``phase``; within a run ``episode`` counts
from 0 and ``behavior_steps`` is cumulative from the run's start, so a run's rows are
its learning curve. Seeds are the independent replicates: every confidence interval
in :func:`summarize` is over seeds (a seed's value is the mean over its houses).
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import tempfile
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from wrra.bench.metrics import (
    Estimate,
    asymptotic_performance,
    mean_ci,
    normalized_area_under_curve,
    time_to_threshold,
)
from wrra.errors import WrraError

__all__ = [
    "COLUMNS",
    "PHASES",
    "EpisodeRow",
    "MethodSummary",
    "ResultsFormatError",
    "read_rows",
    "summarize",
    "write_csv",
    "write_json",
    "write_results",
    "write_summary_md",
]

RESULTS_FORMAT = "wrra-results"
RESULTS_VERSION = 1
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
        for name, value in self.to_dict().items():
            _check(name, value)

    def to_dict(self) -> dict[str, Any]:
        """The row keyed by column name (``return_`` becomes ``"return"``)."""
        return {_column(f.name): getattr(self, f.name) for f in fields(self)}

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> EpisodeRow:
        """Build a row from a mapping keyed by column name; every column is required."""
        missing = [c for c in COLUMNS if c not in values]
        if missing:
            raise ResultsFormatError(f"row lacks column(s) {', '.join(missing)}")
        return cls(**{_field(c): values[c] for c in COLUMNS})


def _column(field_name: str) -> str:
    return "return" if field_name == "return_" else field_name


def _field(column: str) -> str:
    return "return_" if column == "return" else column


COLUMNS: tuple[str, ...] = tuple(_column(f.name) for f in fields(EpisodeRow))

_INT_COLUMNS = frozenset({"seed", "episode", "behaviors", "ticks", "behavior_steps"})
_NON_NEGATIVE = frozenset(
    {"episode", "behaviors", "ticks", "behavior_steps", "path_length", "oracle_length"}
    | {"wall_time"}
)
_FLOAT_COLUMNS = frozenset({"path_length", "oracle_length", "spl", "return", "wall_time"})


def _check(column: str, value: Any) -> None:
    """Raise ResultsFormatError if ``value`` is not valid for ``column``."""
    if column in ("method", "house", "phase"):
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
    elif column in _INT_COLUMNS:
        if isinstance(value, bool | np.bool_) or not isinstance(value, int | np.integer):
            raise ResultsFormatError(f"column {column!r}: expected an integer, got {value!r}")
    elif column in _FLOAT_COLUMNS:
        if isinstance(value, bool | np.bool_) or not isinstance(value, int | float | np.number):
            raise ResultsFormatError(f"column {column!r}: expected a number, got {value!r}")
        if not math.isfinite(value):
            raise ResultsFormatError(f"column {column!r}: expected a finite number, got {value!r}")
    if column in _NON_NEGATIVE and value < 0:
        raise ResultsFormatError(f"column {column!r}: expected a value >= 0, got {value!r}")
    if column == "spl" and not 0.0 <= value <= 1.0:
        raise ResultsFormatError(f"column 'spl': expected a value in [0, 1], got {value!r}")


# --- writing ------------------------------------------------------------------------


def _atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder and a rename."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _atomic_write_text(path: Path, text: str) -> None:
    _atomic_write_bytes(path, text.encode("utf-8"))


def _rows_list(rows: Iterable[EpisodeRow]) -> list[EpisodeRow]:
    out = list(rows)
    for i, row in enumerate(out):
        if not isinstance(row, EpisodeRow):
            raise TypeError(f"row {i} is a {type(row).__name__}, not an EpisodeRow")
    return out


def _csv_cell(value: Any) -> str:
    if isinstance(value, bool | np.bool_):
        return "true" if value else "false"
    if isinstance(value, float | np.floating):
        return repr(float(value))  # repr round-trips exactly
    return str(value)


def _csv_text(rows: Sequence[EpisodeRow]) -> str:
    buf = io.StringIO()
    # RFC 4180's "\r\n": csv quotes a cell holding any terminator character, so a
    # lone "\r" in a name is quoted too (with "\n" alone it was not, and broke rows).
    writer = csv.writer(buf, lineterminator="\r\n")
    writer.writerow(COLUMNS)
    for row in rows:
        writer.writerow([_csv_cell(v) for v in row.to_dict().values()])
    return buf.getvalue()


def _json_value(value: Any) -> Any:
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    return value


def _json_text(rows: Sequence[EpisodeRow], settings: Mapping[str, Any] | None) -> str:
    def dump(value: Any) -> str:
        return json.dumps(value, allow_nan=False, default=str)

    # One row per line keeps the file greppable and diffable, yet it is plain JSON.
    lines = [
        "{",
        f'  "format": {dump(RESULTS_FORMAT)},',
        f'  "version": {RESULTS_VERSION},',
        f'  "settings": {dump(dict(settings or {}))},',
        f'  "columns": {dump(list(COLUMNS))},',
        '  "rows": [',
    ]
    records = [dump({k: _json_value(v) for k, v in row.to_dict().items()}) for row in rows]
    lines.extend(f"    {r}," for r in records[:-1])
    lines.extend(f"    {r}" for r in records[-1:])
    lines += ["  ]", "}"]
    return "\n".join(lines) + "\n"


def write_csv(rows: Iterable[EpisodeRow], path: str | os.PathLike[str]) -> Path:
    """Write rows to a CSV file (header = :data:`COLUMNS`), atomically."""
    path = Path(path)
    _atomic_write_text(path, _csv_text(_rows_list(rows)))
    return path


def write_json(
    rows: Iterable[EpisodeRow],
    path: str | os.PathLike[str],
    settings: Mapping[str, Any] | None = None,
) -> Path:
    """Write rows to a JSON file with a header holding the run's settings, atomically.

    The file is ``{"format": "wrra-results", "version": 1, "settings": {...},
    "columns": [...], "rows": [{column: value, ...}, ...]}``. Settings values that
    JSON cannot hold are written as their ``str``.
    """
    path = Path(path)
    _atomic_write_text(path, _json_text(_rows_list(rows), settings))
    return path


def write_results(
    rows: Iterable[EpisodeRow],
    directory: str | os.PathLike[str],
    settings: Mapping[str, Any] | None = None,
) -> tuple[Path, Path]:
    """Write ``results.csv`` and ``results.json`` into ``directory``.

    Both texts are built before either file is written, so bad rows or settings
    leave no file behind.

    Returns:
        The paths of the CSV and the JSON file.
    """
    rows = _rows_list(rows)
    directory = Path(directory)
    csv_text = _csv_text(rows)
    json_text = _json_text(rows, settings)
    csv_path, json_path = directory / "results.csv", directory / "results.json"
    _atomic_write_text(csv_path, csv_text)
    _atomic_write_text(json_path, json_text)
    return csv_path, json_path


# --- reading ------------------------------------------------------------------------


def _parse_csv_cell(column: str, text: str) -> Any:
    if column in ("method", "house", "phase"):
        return text
    if column == "success":
        lowered = text.strip().lower()
        if lowered in ("true", "1"):
            return True
        if lowered in ("false", "0"):
            return False
        raise ValueError(f"expected true or false, got {text!r}")
    if column in _INT_COLUMNS:
        try:
            return int(text)
        except ValueError:
            raise ValueError(f"expected an integer, got {text!r}") from None
    try:
        return float(text)
    except ValueError:
        raise ValueError(f"expected a number, got {text!r}") from None


def _read_csv(path: Path) -> list[EpisodeRow]:
    with path.open(encoding="utf-8", newline="") as fh:
        reader = csv.reader(fh)
        header = next(reader, None)
        if header is None:
            raise ResultsFormatError(f"{path}: line 1: the file is empty (no header)")
        try:
            _check_columns(header)
        except ResultsFormatError as exc:
            raise ResultsFormatError(f"{path}: line 1: {exc}") from None
        rows = []
        end = reader.line_num
        for record in reader:
            # A quoted cell may span lines: report the line the record starts on.
            line, end = end + 1, reader.line_num
            if not record:
                continue
            try:
                if len(record) != len(header):
                    raise ResultsFormatError(f"{len(record)} fields, expected {len(header)}")
                values = {}
                for column, text in zip(header, record, strict=True):
                    try:
                        values[column] = _parse_csv_cell(column, text)
                    except ValueError as exc:
                        raise ResultsFormatError(f"column {column!r}: {exc}") from None
                rows.append(_row(values))
            except ResultsFormatError as exc:
                raise ResultsFormatError(f"{path}: line {line}{_sep(exc)}{exc}") from None
    return rows


def _json_row_lines(text: str) -> list[int]:
    """The line on which each element of the top-level ``"rows"`` array starts.

    ``json.loads`` keeps no positions, so the top-level object is walked with
    ``raw_decode``; any surprise yields ``[]`` and messages then give the row only.
    """
    decoder = json.JSONDecoder()
    ws = " \t\n\r"

    def skip(i: int) -> int:
        while i < len(text) and text[i] in ws:
            i += 1
        return i

    try:
        i = skip(0)
        if text[i] != "{":
            return []
        i = skip(i + 1)
        while text[i] != "}":
            key, i = decoder.raw_decode(text, i)
            i = skip(i)
            if text[i] != ":":
                return []
            i = skip(i + 1)
            if key == "rows" and text[i] == "[":
                lines, i = [], skip(i + 1)
                while text[i] != "]":
                    lines.append(text.count("\n", 0, i) + 1)
                    _, i = decoder.raw_decode(text, i)
                    i = skip(i)
                    if text[i] == ",":
                        i = skip(i + 1)
                return lines
            _, i = decoder.raw_decode(text, i)
            i = skip(i)
            if text[i] == ",":
                i = skip(i + 1)
    except (IndexError, ValueError):
        pass
    return []


def _read_json(path: Path) -> list[EpisodeRow]:
    text = path.read_text(encoding="utf-8")
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ResultsFormatError(f"{path}: line {exc.lineno}: invalid JSON: {exc.msg}") from None
    if not isinstance(data, dict) or data.get("format") != RESULTS_FORMAT:
        raise ResultsFormatError(f"{path}: not a {RESULTS_FORMAT} file (no 'format' header)")
    if data.get("version") != RESULTS_VERSION:
        raise ResultsFormatError(
            f"{path}: unsupported version {data.get('version')!r} (expected {RESULTS_VERSION})"
        )
    records = data.get("rows")
    if not isinstance(records, list):
        raise ResultsFormatError(f"{path}: 'rows' must be a list")
    lines: list[int] | None = None
    rows = []
    for i, record in enumerate(records):
        try:
            if not isinstance(record, dict):
                raise ResultsFormatError(f"expected an object, got {record!r}")
            _check_columns(record)
            values = dict(record)
            for column in _FLOAT_COLUMNS:
                # JSON writes 1.0 as 1; accept integers where a float is expected.
                if isinstance(values[column], int) and not isinstance(values[column], bool):
                    values[column] = float(values[column])
            rows.append(_row(values))
        except ResultsFormatError as exc:
            lines = _json_row_lines(text) if lines is None else lines
            where = f"line {lines[i]} (row {i})" if i < len(lines) else f"row {i}"
            raise ResultsFormatError(f"{path}: {where}{_sep(exc)}{exc}") from None
    return rows


def _sep(exc: ResultsFormatError) -> str:
    return ", " if str(exc).startswith("column ") else ": "


def _check_columns(columns: Iterable[str]) -> None:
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


def _row(values: Mapping[str, Any]) -> EpisodeRow:
    """Validate every cell (messages start with ``column 'name'``) and build the row."""
    for column in COLUMNS:
        _check(column, values[column])
    return EpisodeRow.from_dict(values)


def read_rows(path: str | os.PathLike[str]) -> list[EpisodeRow]:
    """Read rows back from a ``.csv`` or ``.json`` results file, validating every cell.

    Raises:
        ResultsFormatError: a missing or unknown column, or a malformed value; the
            message names the file, the line (CSV) or row index (JSON) and the column.
        FileNotFoundError: the file does not exist.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".csv":
        return _read_csv(path)
    if suffix == ".json":
        return _read_json(path)
    raise ResultsFormatError(f"{path}: unknown results format {suffix!r} (expected .csv or .json)")


# --- summary ------------------------------------------------------------------------


@dataclass(frozen=True)
class MethodSummary:
    """Per-method results over the target phase, each an estimate over seeds.

    Attributes:
        method: the method's name.
        seeds: the seeds the method ran with, sorted.
        episodes: target-phase episodes over all seeds and houses.
        success_rate: fraction of target episodes that succeeded.
        behaviors: behaviors per target episode.
        path_length: metres travelled per target episode (all episodes).
        spl: SPL per target episode.
        jumpstart: mean performance of the first episodes, minus the scratch
            method's on the same seed when ``jumpstart_baseline`` is set.
        jumpstart_baseline: the scratch method the jumpstart is relative to, or None.
        steps_to_threshold: behavior steps until the moving average reached the
            threshold (infinite if some seed never did).
        threshold_reached: how many seeds reached the threshold on every house.
        auc: area under the performance curve over episodes, divided by its span
            (the average performance while learning).
        asymptotic: mean performance of the last ``window`` episodes.
        source_behavior_steps: behaviors spent in the source phase per seed.
        source_ticks: physics ticks spent in the source phase per seed.
        measure: the performance measure of the curve metrics (``"success"`` or ``"spl"``).
        threshold: the threshold of ``steps_to_threshold``.
        first: the episodes at the start of each run the jumpstart averages.
        window: the moving-average window of ``steps_to_threshold`` and the episodes
            of ``asymptotic``.
    """

    method: str
    seeds: tuple[int, ...]
    episodes: int
    success_rate: Estimate
    behaviors: Estimate
    path_length: Estimate
    spl: Estimate
    jumpstart: Estimate
    jumpstart_baseline: str | None
    steps_to_threshold: Estimate
    threshold_reached: int
    auc: Estimate
    asymptotic: Estimate
    source_behavior_steps: Estimate
    source_ticks: Estimate
    measure: str = "success"
    threshold: float = 0.9
    window: int = 10
    first: int = 1


_MEASURES: dict[str, Callable[[EpisodeRow], float]] = {
    "success": lambda r: float(r.success),
    "spl": lambda r: float(r.spl),
}

_RunKey = tuple[int, str]  # (seed, house)


def _runs(rows: Iterable[EpisodeRow]) -> dict[_RunKey, list[EpisodeRow]]:
    runs: dict[_RunKey, list[EpisodeRow]] = {}
    for row in rows:
        runs.setdefault((row.seed, row.house), []).append(row)
    for key, run in runs.items():
        run.sort(key=lambda r: r.episode)
        episodes = [r.episode for r in run]
        if len(set(episodes)) != len(episodes):
            raise ResultsFormatError(
                f"method {run[0].method!r}, seed {key[0]}, house {key[1]!r}, phase "
                f"{run[0].phase!r}: episode numbers repeat"
            )
    return runs


def _per_seed(values: Mapping[_RunKey, float]) -> dict[int, float]:
    """Mean over a seed's houses (infinite if any house is)."""
    grouped: dict[int, list[float]] = {}
    for (seed, _house), value in values.items():
        grouped.setdefault(seed, []).append(value)
    return {seed: float(np.mean(vs)) for seed, vs in sorted(grouped.items())}


def _first_values(
    runs: Mapping[_RunKey, list[EpisodeRow]], measure: str, first: int
) -> dict[int, float]:
    score = _MEASURES[measure]
    return _per_seed(
        {k: float(np.mean([score(r) for r in run[:first]])) for k, run in runs.items()}
    )


def summarize(
    rows: Iterable[EpisodeRow],
    threshold: float = 0.9,
    window: int = 10,
    first: int = 1,
    scratch: str | None = None,
    measure: str = "success",
    confidence: float = 0.95,
) -> list[MethodSummary]:
    """Summarise each method over its target-phase rows, in order of first appearance.

    Args:
        rows: result rows of any methods, seeds, houses and phases.
        threshold: the performance the moving average must reach for
            ``steps_to_threshold``.
        window: the moving-average window (episodes) of the threshold test, and the
            number of final episodes of the asymptotic performance.
        first: episodes at the start of each run averaged for the jumpstart.
        scratch: the method learning from scratch; jumpstarts are then relative to it
            (paired by seed; unpaired against its mean if no seed is shared).
        measure: the performance measure of the curve metrics, ``"success"`` or ``"spl"``.
        confidence: the level of every interval over seeds.

    Raises:
        ResultsFormatError: ``scratch`` has no target rows, or a run repeats an
            episode number.
        ValueError: an unknown measure.
    """
    if measure not in _MEASURES:
        raise ValueError(f"summarize: unknown measure {measure!r} (expected success or spl)")
    rows = _rows_list(rows)
    methods: dict[str, dict[str, list[EpisodeRow]]] = {}
    for row in rows:
        methods.setdefault(row.method, {"source": [], "target": []})[row.phase].append(row)
    scratch_first: dict[int, float] | None = None
    if scratch is not None:
        target = methods.get(scratch, {}).get("target", [])
        if not target:
            raise ResultsFormatError(f"summarize: scratch method {scratch!r} has no target rows")
        scratch_first = _first_values(_runs(target), measure, first)
    summaries = []
    for method, phases in methods.items():
        if not phases["target"]:
            continue
        summaries.append(
            _summarize_method(
                method,
                phases,
                threshold,
                window,
                first,
                scratch,
                scratch_first,
                measure,
                confidence,
            )
        )
    return summaries


def _summarize_method(
    method: str,
    phases: Mapping[str, list[EpisodeRow]],
    threshold: float,
    window: int,
    first: int,
    scratch: str | None,
    scratch_first: Mapping[int, float] | None,
    measure: str,
    confidence: float,
) -> MethodSummary:
    score = _MEASURES[measure]
    target = phases["target"]
    runs = _runs(target)
    seeds = tuple(sorted({r.seed for r in target}))

    def over_seeds(per_seed: Mapping[int, float]) -> Estimate:
        return mean_ci([per_seed[s] for s in seeds], confidence)

    def episode_mean(attr: str) -> Estimate:
        return over_seeds(
            _per_seed(
                {k: float(np.mean([getattr(r, attr) for r in run])) for k, run in runs.items()}
            )
        )

    firsts = _first_values(runs, measure, first)
    if scratch_first is None:
        jump = over_seeds(firsts)
    else:
        shared = [s for s in seeds if s in scratch_first]
        if shared:
            jump = mean_ci([firsts[s] - scratch_first[s] for s in shared], confidence)
        else:
            base = float(np.mean(list(scratch_first.values())))
            jump = mean_ci([firsts[s] - base for s in seeds], confidence)

    curves = {
        k: (np.array([r.behavior_steps for r in run], float), np.array([score(r) for r in run]))
        for k, run in runs.items()
    }
    to_threshold = _per_seed(
        {k: time_to_threshold(x, y, threshold, window) for k, (x, y) in curves.items()}
    )
    auc = _per_seed(
        {
            k: normalized_area_under_curve(np.arange(len(y), dtype=float), y)
            for k, (_, y) in curves.items()
        }
    )
    asymptote = _per_seed({k: asymptotic_performance(y, window) for k, (_, y) in curves.items()})

    source_steps = {s: 0.0 for s in seeds}
    source_ticks = {s: 0.0 for s in seeds}
    for row in phases["source"]:
        if row.seed in source_steps:
            source_steps[row.seed] += row.behaviors
            source_ticks[row.seed] += row.ticks

    return MethodSummary(
        method=method,
        seeds=seeds,
        episodes=len(target),
        success_rate=episode_mean("success"),
        behaviors=episode_mean("behaviors"),
        path_length=episode_mean("path_length"),
        spl=episode_mean("spl"),
        jumpstart=jump,
        jumpstart_baseline=scratch,
        steps_to_threshold=over_seeds(to_threshold),
        threshold_reached=sum(math.isfinite(v) for v in to_threshold.values()),
        auc=over_seeds(auc),
        asymptotic=over_seeds(asymptote),
        source_behavior_steps=over_seeds(source_steps),
        source_ticks=over_seeds(source_ticks),
        measure=measure,
        threshold=threshold,
        window=window,
        first=first,
    )


def _summary_table(summaries: Sequence[MethodSummary]) -> str:
    threshold = summaries[0].threshold if summaries else 0.9
    header = [
        "method",
        "seeds",
        "success",
        "behaviors",
        "path (m)",
        "SPL",
        "jumpstart",
        f"steps to {threshold:g}",
        "AUC",
        "asymptotic",
        "source steps",
        "source ticks",
    ]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for s in summaries:
        steps = s.steps_to_threshold.format(0)
        if s.threshold_reached < len(s.seeds):
            steps += f" ({s.threshold_reached}/{len(s.seeds)} reached)"
        cells = [
            s.method,
            str(len(s.seeds)),
            s.success_rate.format(),
            s.behaviors.format(1),
            s.path_length.format(1),
            s.spl.format(),
            s.jumpstart.format(),
            steps,
            s.auc.format(),
            s.asymptotic.format(),
            s.source_behavior_steps.format(0),
            s.source_ticks.format(0),
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def write_summary_md(
    summaries: Sequence[MethodSummary],
    path: str | os.PathLike[str],
    title: str = "Transfer benchmark",
) -> Path:
    """Write a markdown table (one row per method) and a legend, atomically."""
    path = Path(path)
    measure = summaries[0].measure if summaries else "success"
    threshold = summaries[0].threshold if summaries else 0.9
    window = summaries[0].window if summaries else 10
    first = summaries[0].first if summaries else 1
    start = (
        f"first-episode {measure}"
        if first == 1
        else f"mean {measure} of the first {first} episodes"
    )
    baselines = sorted({s.jumpstart_baseline for s in summaries if s.jumpstart_baseline})
    jump = f"{start} minus that of `{baselines[0]}` on the same seed" if baselines else start
    level = f"{summaries[0].success_rate.confidence:.0%}" if summaries else "95%"
    legend = [
        f"Values are means over seeds ± the half-width of a {level} t-interval "
        "(no ± with one seed). Target-phase episodes only, except the source columns.",
        "",
        "- success, behaviors, path, SPL: per target episode; SPL = S·ℓ/max(p, ℓ) with ℓ "
        "the oracle's path length.",
        f"- jumpstart: {jump}.",
        f"- steps to {threshold:g}: behavior steps until the mean {measure} of the last "
        f"{window} episodes reached {threshold:g}; ∞ when a seed never did.",
        f"- AUC: area under the {measure} curve over episodes divided by its span "
        "(average performance while learning).",
        f"- asymptotic: mean {measure} of the last {window} episodes.",
        "- source steps / ticks: behavior steps and physics ticks spent on source houses "
        "per seed (the cost of the knowledge transferred).",
    ]
    text = f"# {title}\n\n{_summary_table(summaries)}\n\n" + "\n".join(legend) + "\n"
    _atomic_write_text(path, text)
    return path
