"""Per-family figures on hand-made runs: which episodes count, windows, late SPL."""

from __future__ import annotations

import math

import pytest
from _rows import row
from hypothesis import given
from hypothesis import strategies as st

from wrra.bench.families import family_figures, family_markdown, family_of

FAMILIES = ("eval", "large")


def _run(method, seed, house, successes, spls=None):
    spls = spls or [0.5 if s else 0.0 for s in successes]
    return [
        row(method, seed, house, i, bool(s), spl=p)
        for i, (s, p) in enumerate(zip(successes, spls, strict=True))
    ]


def _group(house):
    return family_of(house, FAMILIES)


def test_figures_split_by_family_and_read_the_same_episodes_of_every_run():
    rows = (
        _run("m", 0, "eval-0", [1, 0, 1, 1])
        + _run("m", 0, "large-0", [0, 0, 1, 1])
        # An SB3-like run with more episodes: the fifth and later do not count.
        + _run("sb3", 0, "eval-0", [1, 1, 1, 1, 0, 0, 0])
    )
    figures = {
        (f.method, f.family): f for f in family_figures(rows, _group, episodes=4, window=2, late=2)
    }
    assert set(figures) == {("m", "eval"), ("m", "large"), ("sb3", "eval")}
    assert figures[("sb3", "eval")].success.mean == 1.0
    m_eval = figures[("m", "eval")]
    assert m_eval.success.mean == pytest.approx(0.75)
    assert m_eval.first_success.mean == 1.0 and m_eval.first_spl.mean == 0.5
    assert m_eval.late_spl.mean == pytest.approx(0.5)  # episodes 3-4 both succeeded
    assert m_eval.late_success.mean == 1.0
    assert figures[("m", "large")].late_success.mean == 1.0
    assert m_eval.late == (3, 4)
    assert m_eval.worst_window_success == pytest.approx(0.5)  # episodes 1-2
    assert figures[("m", "large")].worst_window_success == 0.0
    assert figures[("m", "large")].first_success.mean == 0.0


def test_windows_pool_houses_and_seeds_and_intervals_are_over_seeds():
    rows = (
        _run("m", 0, "eval-0", [1, 1, 0, 0])
        + _run("m", 0, "eval-1", [1, 1, 1, 1])
        + _run("m", 1, "eval-0", [0, 1, 1, 1])
        + _run("m", 1, "eval-1", [1, 1, 1, 1])
    )
    (f,) = family_figures(rows, _group, episodes=4, window=2, late=2)
    assert f.houses == 2
    # Windows 1-2: 7 of 8; 3-4: 6 of 8.
    assert f.worst_window_success == pytest.approx(6 / 8)
    # Seed 0: 6/8, seed 1: 7/8; the estimate is over those two values.
    assert f.success.mean == pytest.approx(13 / 16) and f.success.n == 2
    assert f.success.half_width > 0


def test_source_rows_and_missing_first_episodes_do_not_count():
    rows = [
        *_run("m", 0, "eval-0", [1, 1]),
        row("m", 0, "src", 0, False, phase="source"),
        row("m", 1, "eval-1", 1, True),  # a run without its first episode
    ]
    (f,) = family_figures(rows, _group, episodes=2, window=2)
    assert f.first_success.n == 1 and f.first_success.mean == 1.0
    assert f.houses == 2


def test_windows_count_episodes_by_number_not_by_position():
    # Episode 0 is missing: the first window (episodes 0-1) holds only episode 1's
    # failure; read by position it would pair that failure with episode 2's success.
    rows = [row("m", 0, "eval-0", e, s) for e, s in ((1, False), (2, True), (3, True))]
    (f,) = family_figures(rows, _group, episodes=4, window=2)
    assert f.worst_window_success == 0.0


def test_family_of_names_generated_houses_and_keeps_other_houses_apart():
    assert family_of("eval-12", FAMILIES) == "eval"
    assert family_of("large-0", FAMILIES) == "large"
    assert family_of("grid-0", FAMILIES) == "grid-0"  # not a target family of this run
    assert family_of("my-house", FAMILIES) == "my-house"
    assert family_of("eval", FAMILIES) == "eval"


@given(st.lists(st.booleans(), min_size=1, max_size=30), st.integers(1, 6))
def test_the_worst_window_is_never_above_the_mean_of_whole_windows(successes, window):
    rows = _run("m", 0, "eval-0", successes)
    (f,) = family_figures(rows, _group, episodes=len(successes), window=window)
    whole = len(successes) // window * window
    if whole == 0:
        assert math.isnan(f.worst_window_success)
    else:
        assert f.worst_window_success <= sum(successes[:whole]) / whole + 1e-12
        assert 0.0 <= f.worst_window_success <= 1.0


def test_markdown_has_a_row_per_method_and_family_and_names_the_late_episodes():
    rows = _run("m", 0, "eval-0", [1, 1, 1]) + _run("m", 0, "large-0", [0, 1, 1])
    text = family_markdown(family_figures(rows, _group, episodes=3, window=1, late=2), window=1)
    lines = [line for line in text.splitlines() if line.startswith("| ")]
    assert lines[0].split(" | ")[6:8] == ["success, episodes 2–3", "SPL, episodes 2–3"]
    assert [line.split(" | ")[0:2] for line in lines[1:]] == [["| eval", "m"], ["| large", "m"]]
    assert family_markdown([]) == ""


def test_bad_counts_are_refused():
    with pytest.raises(ValueError, match="window must be an int >= 1"):
        family_figures([], _group, episodes=3, window=0)
