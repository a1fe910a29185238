"""Result rows, their files and the per-method summary."""

from __future__ import annotations

import csv
import json
import math
from dataclasses import replace

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from wrra.bench.results import (
    COLUMNS,
    EpisodeRow,
    ResultsFormatError,
    read_rows,
    summarize,
    write_csv,
    write_json,
    write_results,
    write_summary_md,
)

T_975_1 = 12.7062047  # t quantile, 1 degree of freedom, from a printed table


def row(method="m", seed=0, house="h", episode=0, success=True, behaviors=1, **kw):
    values = dict(
        method=method,
        seed=seed,
        house=house,
        episode=episode,
        success=success,
        behaviors=behaviors,
        ticks=10 * behaviors,
        path_length=2.0,
        oracle_length=1.5,
        spl=0.75 if success else 0.0,
        return_=1.0 if success else -1.0,
        behavior_steps=behaviors,
        phase="target",
        wall_time=0.01,
    )
    values.update(kw)
    return EpisodeRow(**values)


def run(method, seed, successes, behaviors, house="h", phase="target", ticks=None):
    """Rows of one run with cumulative behavior steps."""
    rows, total = [], 0
    for i, (s, b) in enumerate(zip(successes, behaviors, strict=True)):
        total += b
        rows.append(
            row(
                method,
                seed,
                house,
                i,
                bool(s),
                b,
                behavior_steps=total,
                phase=phase,
                ticks=ticks[i] if ticks else 10 * b,
            )
        )
    return rows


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


def test_a_malformed_json_row_names_file_line_and_column(tmp_path):
    path = write_json(ROWS, tmp_path / "results.json")
    lines = path.read_text().splitlines()
    # {, format, version, settings, columns, "rows": [ -> row 1 is on line 8
    assert '"episode": 1' in lines[7]
    lines[7] = lines[7].replace('"success": true', '"success": "yes"')
    path.write_text("\n".join(lines))
    with pytest.raises(
        ResultsFormatError, match=r"results.json: line 8 \(row 1\), column 'success'"
    ):
        read_rows(path)


def test_json_errors_find_the_line_in_any_layout(tmp_path):
    path = write_json(ROWS, tmp_path / "results.json")
    data = json.loads(path.read_text())
    data["rows"][1]["ticks"] = -3
    # indent=2: 5 lines of header, 14 column names, "]," and "rows": [ take lines 1-21,
    # each row object then takes 16 lines, so row 1 opens on line 38.
    path.write_text(json.dumps(data, indent=2))
    with pytest.raises(ResultsFormatError, match=r"line 38 \(row 1\), column 'ticks'.*>= 0"):
        read_rows(path)
    del data["rows"][1]["success"]
    path.write_text(json.dumps(data))
    with pytest.raises(ResultsFormatError, match=r"line 1 \(row 1\): missing column\(s\) success"):
        read_rows(path)


def test_json_header_and_syntax_are_checked(tmp_path):
    path = tmp_path / "r.json"
    path.write_text('{"format": "wrra-results", "version": 99, "rows": []}')
    with pytest.raises(ResultsFormatError, match="unsupported version 99"):
        read_rows(path)
    path.write_text('{"format": "wrra-results",\n "version": 1,\n "rows": [}')
    with pytest.raises(ResultsFormatError, match="line 3: invalid JSON"):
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


# --- summary ------------------------------------------------------------------------


def _two_methods():
    return (
        run("scratch", 0, [0, 0, 1, 1], [5, 4, 3, 2])
        + run("scratch", 1, [0, 1, 1, 1], [6, 3, 2, 2])
        + run("transfer", 0, [1, 1], [10, 20], house="src", phase="source", ticks=[100, 200])
        + run("transfer", 1, [1], [40], house="src", phase="source", ticks=[500])
        + run("transfer", 0, [1, 1, 1, 1], [2, 2, 2, 2])
        + run("transfer", 1, [0, 1, 1, 1], [3, 2, 2, 2])
    )


def test_summary_on_hand_made_runs():
    scratch, transfer = summarize(
        _two_methods(), threshold=1.0, window=2, first=1, scratch="scratch"
    )
    assert (scratch.method, transfer.method) == ("scratch", "transfer")
    assert scratch.seeds == (0, 1) and scratch.episodes == 8

    # success rate per seed .5 and .75; sd/sqrt(2) = .125
    assert scratch.success_rate.mean == pytest.approx(0.625)
    assert scratch.success_rate.half_width == pytest.approx(T_975_1 * 0.125, rel=1e-6)
    assert scratch.behaviors.mean == pytest.approx((3.5 + 3.25) / 2)
    assert scratch.spl.mean == pytest.approx(0.75 * 0.625)
    # the last two episodes both succeed first at steps 14 (seed 0) and 11 (seed 1)
    assert scratch.steps_to_threshold.mean == pytest.approx(12.5)
    assert scratch.threshold_reached == 2
    # trapezoids over episodes 0..3, divided by 3: 1.5/3 and 2.5/3
    assert scratch.auc.mean == pytest.approx((0.5 + 2.5 / 3) / 2)
    assert scratch.asymptotic.mean == pytest.approx(1.0)
    assert scratch.jumpstart.mean == pytest.approx(0.0)
    assert scratch.source_behavior_steps.mean == 0.0

    # first episodes 1 and 0 against scratch's 0 and 0
    assert transfer.jumpstart.mean == pytest.approx(0.5)
    assert transfer.jumpstart_baseline == "scratch"
    assert transfer.steps_to_threshold.mean == pytest.approx((4 + 7) / 2)
    assert transfer.auc.mean == pytest.approx((1.0 + 2.5 / 3) / 2)
    assert transfer.episodes == 8  # source rows are not target episodes
    assert transfer.source_behavior_steps.mean == pytest.approx((30 + 40) / 2)
    assert transfer.source_ticks.mean == pytest.approx((300 + 500) / 2)


def test_summary_without_scratch_uses_absolute_first_episode_performance():
    _, transfer = summarize(_two_methods(), threshold=1.0, window=2)
    assert transfer.jumpstart.mean == pytest.approx(0.5)
    assert transfer.jumpstart_baseline is None
    scratch, _ = summarize(_two_methods(), first=2, window=2)
    assert scratch.jumpstart.mean == pytest.approx((0.0 + 0.5) / 2)


def test_summary_averages_houses_within_a_seed_and_keeps_never_as_infinite():
    rows = (
        run("m", 0, [1, 1], [1, 1], house="a")
        + run("m", 0, [0, 1], [1, 1], house="b")
        + run("m", 1, [0, 0], [1, 1], house="a")
    )
    (s,) = summarize(rows, threshold=1.0, window=1)
    # seed 0: houses .. 1.0 and .5 -> .75; seed 1: 0
    assert s.success_rate.mean == pytest.approx((0.75 + 0.0) / 2)
    assert s.steps_to_threshold.mean == math.inf
    assert s.threshold_reached == 1


def test_summary_measure_spl_and_errors():
    (s,) = summarize(run("m", 0, [0, 1], [1, 1]), measure="spl", threshold=0.75, window=1)
    assert s.asymptotic.mean == pytest.approx(0.75)
    assert s.steps_to_threshold.mean == 2.0
    with pytest.raises(ValueError, match="unknown measure"):
        summarize([], measure="reward")
    with pytest.raises(ResultsFormatError, match="scratch method 'x'"):
        summarize(run("m", 0, [1], [1]), scratch="x")
    with pytest.raises(ResultsFormatError, match="episode numbers repeat"):
        summarize(run("m", 0, [1], [1]) + run("m", 0, [1], [1]))


def test_summary_markdown_has_one_row_per_method_and_a_legend(tmp_path):
    rows = _two_methods() + run("never", 0, [0, 0], [1, 1]) + run("never", 1, [1, 1], [1, 1])
    summaries = summarize(rows, threshold=1.0, window=2, scratch="scratch")
    path = write_summary_md(summaries, tmp_path / "summary.md")
    text = path.read_text()
    table = [line for line in text.splitlines() if line.startswith("| ")]
    assert len(table) == 1 + 3  # header and three methods
    assert "steps to 1" in table[0]
    transfer = next(line for line in table if line.startswith("| transfer "))
    assert "0.50 ± " in transfer  # jumpstart
    assert "35 ± " in transfer  # source steps
    never = next(line for line in table if line.startswith("| never "))
    assert "∞ (1/2 reached)" in never
    assert "minus that of `scratch`" in text
    assert "last 2 episodes" in text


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
