"""Result files: rows to and from CSV and JSON, written atomically.

The standard library's :mod:`csv` and :mod:`json` do the work, not pandas: rows are a
fixed schema that :class:`~wrra.bench.schema.EpisodeRow` validates, floats round-trip
exactly through ``repr``, :class:`csv.reader` knows the line a record starts on (so
errors name it), and nothing heavier than the standard library is imported. JSON is
read through :func:`wrra.jsonfile.parse_json` (duplicate keys, ``NaN`` and huge
integers are errors). Each row is validated once, when it is built.
"""

from __future__ import annotations

import csv
import io
import json
import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from wrra.bench.schema import (
    COLUMNS,
    FLOAT_COLUMNS,
    INT_COLUMNS,
    STR_COLUMNS,
    EpisodeRow,
    ResultsFormatError,
    check_columns,
)
from wrra.files import atomic_write_text
from wrra.jsonfile import parse_json

__all__ = [
    "RESULTS_FORMAT",
    "RESULTS_VERSION",
    "csv_text",
    "json_text",
    "parse_json_rows",
    "read_results_json",
    "read_rows",
    "write_csv",
    "write_json",
    "write_results",
]

RESULTS_FORMAT = "wrra-results"
RESULTS_VERSION = 1


def _rows_list(rows: Iterable[EpisodeRow]) -> list[EpisodeRow]:
    out = list(rows)
    for i, row in enumerate(out):
        if not isinstance(row, EpisodeRow):
            raise TypeError(f"row {i} is a {type(row).__name__}, not an EpisodeRow")
    return out


# --- writing ------------------------------------------------------------------------


def _csv_cell(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)  # repr round-trips exactly
    return str(value)


def csv_text(rows: Iterable[EpisodeRow]) -> str:
    """The CSV file's text: a header of :data:`COLUMNS`, then one record per row."""
    buf = io.StringIO()
    # RFC 4180's "\r\n": csv then quotes a cell holding any line break, "\r" included.
    writer = csv.writer(buf, lineterminator="\r\n")
    writer.writerow(COLUMNS)
    for row in _rows_list(rows):
        writer.writerow([_csv_cell(v) for v in row.to_dict().values()])
    return buf.getvalue()


def json_text(rows: Iterable[EpisodeRow], settings: Mapping[str, Any] | None = None) -> str:
    """The JSON file's text: a header with ``settings``, then one row object per line.

    Settings values that JSON cannot hold are written as their ``str``.
    """

    def dump(value: Any) -> str:
        return json.dumps(value, allow_nan=False, default=str)

    records = [dump(row.to_dict()) for row in _rows_list(rows)]
    # One row per line keeps the file greppable and diffable, yet it is plain JSON.
    body = ",\n".join(f"    {r}" for r in records)
    return (
        "{\n"
        f'  "format": {dump(RESULTS_FORMAT)},\n'
        f'  "version": {RESULTS_VERSION},\n'
        f'  "settings": {dump(dict(settings or {}))},\n'
        f'  "columns": {dump(list(COLUMNS))},\n'
        f'  "rows": [\n{body}{chr(10) if records else ""}  ]\n'
        "}\n"
    )


def write_csv(rows: Iterable[EpisodeRow], path: str | os.PathLike[str]) -> Path:
    """Write rows to a CSV file (header = :data:`COLUMNS`), atomically."""
    text = csv_text(rows)
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    return atomic_write_text(path, text)


def write_json(
    rows: Iterable[EpisodeRow],
    path: str | os.PathLike[str],
    settings: Mapping[str, Any] | None = None,
) -> Path:
    """Write rows to a JSON file with a header holding the run's settings, atomically.

    The file is ``{"format": "wrra-results", "version": 1, "settings": {...},
    "columns": [...], "rows": [{column: value, ...}, ...]}``.
    """
    text = json_text(rows, settings)
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    return atomic_write_text(path, text)


def write_results(
    rows: Iterable[EpisodeRow],
    directory: str | os.PathLike[str],
    settings: Mapping[str, Any] | None = None,
) -> tuple[Path, Path]:
    """Write ``results.csv`` and ``results.json`` into ``directory`` (created if needed).

    Both texts are built before either file is written, so bad rows or settings
    leave no file behind.

    Returns:
        The paths of the CSV and the JSON file.
    """
    rows = _rows_list(rows)
    directory = Path(directory)
    texts = csv_text(rows), json_text(rows, settings)
    directory.mkdir(parents=True, exist_ok=True)
    csv_path, json_path = directory / "results.csv", directory / "results.json"
    atomic_write_text(csv_path, texts[0])
    atomic_write_text(json_path, texts[1])
    return csv_path, json_path


# --- reading ------------------------------------------------------------------------


def _parse_csv_cell(column: str, text: str) -> Any:
    if column in STR_COLUMNS:
        return text
    if column == "success":
        lowered = text.strip().lower()
        if lowered in ("true", "1"):
            return True
        if lowered in ("false", "0"):
            return False
        raise ResultsFormatError(f"column 'success': expected true or false, got {text!r}")
    kind, convert = ("an integer", int) if column in INT_COLUMNS else ("a number", float)
    try:
        return convert(text)
    except ValueError:
        raise ResultsFormatError(f"column {column!r}: expected {kind}, got {text!r}") from None


def _where(prefix: str, exc: ResultsFormatError) -> str:
    sep = ", " if str(exc).startswith("column ") else ": "
    return f"{prefix}{sep}{exc}"


def _read_csv(path: Path) -> list[EpisodeRow]:
    with path.open(encoding="utf-8", newline="") as fh:
        reader = csv.reader(fh)
        header = next(reader, None)
        if header is None:
            raise ResultsFormatError(f"{path}: line 1: the file is empty (no header)")
        try:
            check_columns(header)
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
                values = {c: _parse_csv_cell(c, t) for c, t in zip(header, record, strict=True)}
                rows.append(EpisodeRow.from_dict(values))
            except ResultsFormatError as exc:
                raise ResultsFormatError(_where(f"{path}: line {line}", exc)) from None
    return rows


def parse_json_rows(records: Any, where: str) -> list[EpisodeRow]:
    """Rows from the decoded ``"rows"`` array of a results file; errors name the row."""
    if not isinstance(records, list):
        raise ResultsFormatError(f"{where}: 'rows' must be a list")
    rows = []
    for i, record in enumerate(records):
        try:
            if not isinstance(record, dict):
                raise ResultsFormatError(f"expected an object, got {record!r}")
            values = dict(record)
            for column in FLOAT_COLUMNS:
                # JSON writes 1.0 as 1; accept integers where a float is expected.
                value = values.get(column)
                if isinstance(value, int) and not isinstance(value, bool):
                    values[column] = float(value)
            rows.append(EpisodeRow.from_dict(values))
        except ResultsFormatError as exc:
            raise ResultsFormatError(_where(f"{where}: row {i}", exc)) from None
    return rows


def read_results_json(path: str | os.PathLike[str]) -> tuple[dict[str, Any], list[EpisodeRow]]:
    """The settings and rows of a ``.json`` results file."""
    path = Path(path)
    data = parse_json(path.read_bytes(), str(path), ResultsFormatError)
    if not isinstance(data, dict) or data.get("format") != RESULTS_FORMAT:
        raise ResultsFormatError(f"{path}: not a {RESULTS_FORMAT} file (no 'format' header)")
    if data.get("version") != RESULTS_VERSION:
        raise ResultsFormatError(
            f"{path}: unsupported version {data.get('version')!r} (expected {RESULTS_VERSION})"
        )
    settings = data.get("settings", {})
    if not isinstance(settings, dict):
        raise ResultsFormatError(f"{path}: 'settings' must be an object")
    return settings, parse_json_rows(data.get("rows"), str(path))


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
        return read_results_json(path)[1]
    raise ResultsFormatError(f"{path}: unknown results format {suffix!r} (expected .csv or .json)")
