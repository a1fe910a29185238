"""Result rows and their CSV and JSON files."""

from __future__ import annotations

import csv
import json
import math
from dataclasses import replace

import pytest
from _rows import row
from hypothesis import given, settings
from hypothesis import strategies as st

from wrra.bench.files import read_rows, write_csv, write_json, write_results
from wrra.bench.schema import COLUMNS, ResultsFormatError

# --- rows ---------------------------------------------------------------------------


def test_columns_name_return_without_underscore():
    assert COLUMNS[10] == "return"
    assert "return_" not in COLUMNS
    assert row().to_dict()["return"] == 1.0


@pytest.mark.parametrize(
    ("change", "column"),
    [
        ({"phase": "train"}, "phase"),
        ({"ticks": -1}, "ticks"),
        ({"success": 1}, "success"),
        ({"seed": 1.5}, "seed"),
        ({"spl": 1.2}, "spl"),
        ({"path_length": math.nan}, "path_length"),
        ({"method": ""}, "method"),
        ({"episode": True}, "episode"),
    ],
)
def test_episode_row_rejects_bad_values_naming_the_column(change, column):
    with pytest.raises(ResultsFormatError, match=f"'{column}'"):
        replace(row(), **change)


# --- files --------------------------------------------------------------------------

ROWS = [
    row("a", 0, "eval-1", 0, False, 3, path_length=0.1 + 0.2, spl=0.0),
    row("a", 0, "eval-1", 1, True, 2, behavior_steps=5, wall_time=1 / 3),
    row("b, quoted", 7, "eval-2", 0, True, 4, phase="source", return_=-2.5),
]


def test_csv_and_json_round_trip_exactly(tmp_path):
    csv_path, json_path = write_results(ROWS, tmp_path / "out", settings={"seeds": 2})
    assert read_rows(csv_path) == ROWS
    assert read_rows(json_path) == ROWS
    header = json.loads(json_path.read_text())
    assert header["settings"] == {"seeds": 2}
    assert header["columns"] == list(COLUMNS)
    assert header["rows"][1]["return"] == 1.0
    with csv_path.open() as fh:
        assert next(csv.reader(fh)) == list(COLUMNS)


def test_an_empty_result_set_round_trips(tmp_path):
    write_csv([], tmp_path / "r.csv")
    write_json([], tmp_path / "r.json")
    assert read_rows(tmp_path / "r.csv") == []
    assert read_rows(tmp_path / "r.json") == []


@settings(max_examples=30, deadline=None)
@given(
    st.lists(
        st.builds(
            row,
            method=st.text(min_size=1, max_size=8).filter(lambda s: s.strip() == s and s),
            seed=st.integers(-(2**40), 2**40),
            episode=st.integers(0, 10**6),
            success=st.booleans(),
            behaviors=st.integers(0, 1000),
            path_length=st.floats(0, 1e6),
            wall_time=st.floats(0, 1e3),
            return_=st.floats(-1e9, 1e9),
        ),
        max_size=5,
    )
)
def test_any_valid_rows_round_trip(tmp_path_factory, rows):
    out = tmp_path_factory.mktemp("rt")
    csv_path, json_path = write_results(rows, out)
    assert read_rows(csv_path) == rows
    assert read_rows(json_path) == rows


def _write_csv_lines(path, lines):
    path.write_text("\n".join(lines) + "\n")


def test_a_malformed_csv_cell_names_file_line_and_column(tmp_path):
    csv_path = write_csv(ROWS, tmp_path / "results.csv")
    lines = csv_path.read_text().splitlines()
    cells = lines[2].split(",")
    cells[COLUMNS.index("spl")] = "abc"
    lines[2] = ",".join(cells)
    _write_csv_lines(csv_path, lines)
    with pytest.raises(ResultsFormatError) as err:
        read_rows(csv_path)
    message = str(err.value)
    assert "results.csv" in message and "line 3" in message and "'spl'" in message


@pytest.mark.parametrize(
    ("column", "text", "expected"),
    [
        ("success", "maybe", "true or false"),
        ("ticks", "1.5", "integer"),
        ("phase", "eval", "source, target"),
        ("behaviors", "-2", ">= 0"),
    ],
)
def test_each_bad_csv_value_is_reported(tmp_path, column, text, expected):
    csv_path = write_csv(ROWS[:1], tmp_path / "r.csv")
    lines = csv_path.read_text().splitlines()
    cells = lines[1].split(",")
    cells[COLUMNS.index(column)] = text
    _write_csv_lines(csv_path, [lines[0], ",".join(cells)])
    with pytest.raises(ResultsFormatError, match=f"line 2, column '{column}'.*{expected}"):
        read_rows(csv_path)


def test_missing_or_unknown_csv_columns_are_reported(tmp_path):
    path = tmp_path / "r.csv"
    _write_csv_lines(path, [",".join(c for c in COLUMNS if c != "ticks") + ",extra"])
    with pytest.raises(ResultsFormatError, match=r"line 1: missing column\(s\) ticks; unknown"):
        read_rows(path)
    _write_csv_lines(path, [",".join(COLUMNS), "a,0"])
    with pytest.raises(ResultsFormatError, match="line 2: 2 fields, expected 14"):
        read_rows(path)
    path.write_text("")
    with pytest.raises(ResultsFormatError, match="empty"):
        read_rows(path)


def test_a_malformed_json_row_names_file_row_and_column(tmp_path):
    path = write_json(ROWS, tmp_path / "results.json")
    data = json.loads(path.read_text())
    data["rows"][1]["success"] = "yes"
    path.write_text(json.dumps(data, indent=2))
    with pytest.raises(ResultsFormatError, match=r"results.json: row 1, column 'success'"):
        read_rows(path)
    data["rows"][1]["success"] = True
    data["rows"][1]["ticks"] = -3
    path.write_text(json.dumps(data))
    with pytest.raises(ResultsFormatError, match=r"row 1, column 'ticks'.*>= 0"):
        read_rows(path)
    del data["rows"][1]["ticks"]
    path.write_text(json.dumps(data))
    with pytest.raises(ResultsFormatError, match=r"row 1: missing column\(s\) ticks"):
        read_rows(path)


def test_json_is_read_strictly(tmp_path):
    path = write_json(ROWS[:1], tmp_path / "results.json")
    text = path.read_text()
    path.write_text(text.replace('"seed": 0,', '"seed": 0, "seed": 1,'))
    with pytest.raises(ResultsFormatError, match="duplicate key 'seed'"):
        read_rows(path)
    path.write_text(text.replace('"path_length": 0.30000000000000004', '"path_length": NaN'))
    with pytest.raises(ResultsFormatError, match="NaN"):
        read_rows(path)


def test_json_header_and_syntax_are_checked(tmp_path):
    path = tmp_path / "r.json"
    path.write_text('{"format": "wrra-results", "version": 99, "rows": []}')
    with pytest.raises(ResultsFormatError, match="unsupported version 99"):
        read_rows(path)
    path.write_text('{"format": "wrra-results",\n "version": 1,\n "rows": [}')
    with pytest.raises(ResultsFormatError, match=r"r\.json: line 3 column"):
        read_rows(path)
    with pytest.raises(ResultsFormatError, match=r"expected \.csv or \.json"):
        read_rows(tmp_path / "r.txt")


def test_a_failed_write_leaves_the_old_files_alone(tmp_path):
    write_results(ROWS, tmp_path)
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    with pytest.raises(TypeError, match="row 1 is a dict"):
        write_results([ROWS[0], ROWS[1].to_dict()], tmp_path)
    after = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    assert after == before  # no temporary file left, nothing overwritten


def test_csv_lines_count_quoted_cells_that_span_lines(tmp_path):
    rows = [replace(ROWS[0], method="two\nlines"), ROWS[1]]
    path = write_csv(rows, tmp_path / "r.csv")
    assert read_rows(path) == rows
    text = path.read_text().replace(",true,", ",maybe,")  # row 1's success, on line 4
    path.write_text(text)
    with pytest.raises(ResultsFormatError, match=r"line 4, column 'success'"):
        read_rows(path)


def test_a_carriage_return_in_a_name_round_trips(tmp_path):
    rows = [replace(ROWS[0], method="0\r0", house="a\r\nb")]
    path = write_csv(rows, tmp_path / "r.csv")
    assert read_rows(path) == rows
